#include "estimation/huge_pages.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>

namespace hilt::estimation {

void advise_huge_pages(void* data, std::size_t bytes) noexcept {
  constexpr std::uintptr_t kHuge = std::uintptr_t{1} << 21;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
}

void populate_pages(void* data, std::size_t bytes) noexcept {
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t kPage = 4096;
  const auto begin = reinterpret_cast<std::uintptr_t>(data) & ~(kPage - 1);
  const auto end = reinterpret_cast<std::uintptr_t>(data) + bytes;
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

PagePrefaulter::PagePrefaulter(std::vector<Array> arrays, std::size_t capacity, std::size_t ahead)
    : arrays_(std::move(arrays)), capacity_(capacity), ahead_(ahead), thread_([this] { run(); }) {}

PagePrefaulter::~PagePrefaulter() {
  stop_ = true;
  filled_ = capacity_;
  filled_.notify_one();
  thread_.join();
}

void PagePrefaulter::report(std::size_t n) noexcept {
  next_report_ = n + kStep;
  filled_.store(n);
  filled_.notify_one();
}

void PagePrefaulter::run() noexcept {
  for (std::size_t at = 0; at < capacity_ && !stop_; at += kStep) {
    for (std::size_t seen = filled_.load(); seen + ahead_ < at && !stop_; seen = filled_.load()) {
      filled_.wait(seen);
    }
    const std::size_t count = std::min(kStep, capacity_ - at);
    for (const Array& a : arrays_) {
      populate_pages(static_cast<char*>(a.data) + at * a.element_bytes, count * a.element_bytes);
    }
  }
}

}  // namespace hilt::estimation
