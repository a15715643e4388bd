#pragma once
// Private to rins_io's .cpp files: one Asio operation with a timeout. Boost 1.74 has no
// cancel_after, so each operation gets a steady_timer that cancels it when it expires.
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/system/error_code.hpp>
#include <chrono>

#include "rins_io/link.hpp"

namespace hilt::rins_io::detail {

struct TimedResult {
  boost::system::error_code ec;
  std::size_t size = 0;
  bool timed_out = false;
  SteadyTime done_at{};
};

// start(handler) begins the operation with a handler(ec, size); cancel() aborts it. Runs the
// io_context until the operation and its timer have both finished.
template <class Start, class Cancel>
TimedResult run_with_timeout(boost::asio::io_context& io, boost::asio::steady_timer& timer,
                             std::chrono::steady_clock::duration timeout, Start start,
                             Cancel cancel) {
  TimedResult result;
  bool done = false;
  start([&](const boost::system::error_code& ec, std::size_t size) {
    done = true;
    result.ec = ec;
    result.size = size;
    result.done_at = std::chrono::steady_clock::now();
    timer.cancel();
  });
  timer.expires_after(timeout);
  timer.async_wait([&](const boost::system::error_code& ec) {
    if (!ec && !done) {
      result.timed_out = true;
      cancel();
    }
  });
  io.restart();
  io.run();
  return result;
}

}  // namespace hilt::rins_io::detail
