#pragma once
// Large arrays of the series (about 70 MB for a 2 h capture) on transparent huge pages where the
// kernel offers them on request (THP "madvise" mode, Debian's default): one page fault per 2 MiB
// instead of one per 4 KiB. On this VM a fault costs about 7 us, so a 2 h capture's 25 000 small
// faults were a third of `hilt analyze`'s time.
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace hilt::estimation {

// Advises the kernel to back [data, data + bytes) with huge pages (the 2 MiB-aligned part of it;
// nothing happens where it refuses).
void advise_huge_pages(void* data, std::size_t bytes) noexcept;

// Has the kernel fault in [data, data + bytes) now, in one system call (MADV_POPULATE_WRITE, Linux
// 5.14), rather than at the first write of each page; nothing happens where it refuses.
void populate_pages(void* data, std::size_t bytes) noexcept;

// v.reserve(n), the new storage advised before it is first touched.
template <class T>
void reserve_on_huge_pages(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

// Faults in the pages of arrays that are filled front to back, on a helper thread that keeps
// `ahead` elements in front of the filler: the kernel zeroes them there (about 1 GB/s on this VM)
// instead of on the filler's thread at its first writes, and never more than `ahead` elements
// beyond what is filled (the arrays may be reserved for more than will come).
class PagePrefaulter {
 public:
  struct Array {
    void* data;
    std::size_t element_bytes;
  };
  PagePrefaulter(std::vector<Array> arrays, std::size_t capacity, std::size_t ahead);
  ~PagePrefaulter();
  PagePrefaulter(const PagePrefaulter&) = delete;
  PagePrefaulter& operator=(const PagePrefaulter&) = delete;

  // The filler has written elements [0, n).
  void filled(std::size_t n) noexcept {
    if (n >= next_report_) report(n);
  }

 private:
  static constexpr std::size_t kStep = 1 << 16;  // elements faulted in per system call and array
  void report(std::size_t n) noexcept;
  void run() noexcept;

  std::vector<Array> arrays_;
  std::size_t capacity_, ahead_;
  std::size_t next_report_ = kStep;  // filler's thread only
  std::atomic<std::size_t> filled_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace hilt::estimation
