#pragma once
// Large arrays of the series (about 70 MB for a 2 h capture) on transparent huge pages where the
// kernel offers them on request (THP "madvise" mode, Debian's default): one page fault per 2 MiB
// instead of one per 4 KiB. On this VM a fault costs about 7 us, so a 2 h capture's 25 000 small
// faults were a third of `hilt analyze`'s time.
#include <cstddef>
#include <vector>

namespace hilt::estimation {

// Advises the kernel to back [data, data + bytes) with huge pages (the 2 MiB-aligned part of it;
// nothing happens where it refuses).
void advise_huge_pages(void* data, std::size_t bytes) noexcept;

// v.reserve(n), the new storage advised before it is first touched.
template <class T>
void reserve_on_huge_pages(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace hilt::estimation
