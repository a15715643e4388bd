#include "rins_io/link_receiver.hpp"

namespace hilt::rins {

std::size_t LinkReceiver::poll(std::chrono::milliseconds timeout) {
  const ReadResult r = link_.read_some(buffer_, timeout);
  if (r.size == 0) return 0;
  last_received_at_ = r.received_at;
  const std::span<const std::uint8_t> bytes(buffer_.data(), r.size);
  if (raw_ != nullptr) raw_->on_bytes(bytes);
  parser_.feed(bytes);
  return r.size;
}

}  // namespace hilt::rins
