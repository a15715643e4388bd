#include "rins_io/read_pacer.hpp"

#include <algorithm>

namespace hilt::rins_io {

void ReadPacer::on_read(std::size_t bytes, Clock::time_point at) noexcept {
  if (bytes == 0) {
    // Silence: read again at once (the read itself waits for the next byte), and measure the rate
    // afresh when the stream comes back, since it may come back faster.
    have_data_ = false;
    next_read_ = at;
    return;
  }
  const double since_s = std::chrono::duration<double>(at - last_data_).count();
  const bool known = have_data_ && since_s > 0;
  have_data_ = true;
  last_data_ = at;
  if (!known) {
    next_read_ = at;
    return;
  }
  rate_ = static_cast<double>(bytes) / since_s;
  const auto fill = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(static_cast<double>(options_.bytes_per_read) / rate_));
  next_read_ = at + std::min(fill, options_.max_wait);
}

}  // namespace hilt::rins_io
