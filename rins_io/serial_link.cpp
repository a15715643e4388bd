#include "rins_io/serial_link.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>

#include <boost/asio/read.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <thread>

#include "rins_io/asio_timed.hpp"
#include "rins_io/line_events.hpp"

namespace hilt::rins_io {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {

using Clock = std::chrono::steady_clock;

template <class Option>
void set_option(asio::serial_port& port, const Option& option, const std::string& device,
                const std::string& what) {
  error_code ec;
  port.set_option(option, ec);
  if (ec) throw LinkError("cannot configure " + device + " (" + what + "): " + ec.message());
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", s);
  return buf;
}

}  // namespace

struct SerialLink::Impl {
  SerialSettings settings;
  std::string spec;
  asio::io_context io;
  asio::serial_port port{io};
  asio::steady_timer timer{io};
  bool closed = false;
  bool lost = false;  // the device went; re-opening it for settings.reconnect_s
  std::string lost_reason, last_error;
  detail::LineEvents line;

  // Opens and configures the device; throws LinkError naming it.
  void open() {
    const std::string& device = settings.device;
    error_code ec;
    port.open(device, ec);
    if (ec) {
      std::string message = "cannot open " + device + ": " + ec.message();
      if (ec.value() == EBUSY) message += " (another program has it open)";
      throw LinkError(message);
    }
    // Exclusive use: a second opener gets EBUSY (TIOCEXCL) or fails the lock (root bypasses
    // TIOCEXCL, not flock), instead of two programs splitting the bytes between them.
    const int fd = port.native_handle();
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      port.close(ec);
      throw LinkError("cannot open " + device + ": " +
                      (err == EWOULDBLOCK ? std::string("device busy (another program has it open)")
                                          : std::strerror(err)));
    }
    ::ioctl(fd, TIOCEXCL);
    try {
      configure();
    } catch (...) {
      port.close(ec);
      throw;
    }
  }

  void configure() {
    const std::string& device = settings.device;
    using asio::serial_port_base;
    set_option(port, serial_port_base::baud_rate(settings.baud), device,
               "baud " + std::to_string(settings.baud));
    set_option(port, serial_port_base::character_size(8), device, "8 data bits");
    set_option(port,
               serial_port_base::parity(
                   settings.parity == Parity::kNone  ? serial_port_base::parity::none
                   : settings.parity == Parity::kOdd ? serial_port_base::parity::odd
                                                     : serial_port_base::parity::even),
               device, "parity");
    set_option(port,
               serial_port_base::stop_bits(settings.stop_bits == StopBits::kOne
                                               ? serial_port_base::stop_bits::one
                                               : serial_port_base::stop_bits::two),
               device, "stop bits");
    set_option(port,
               serial_port_base::flow_control(settings.flow == FlowControl::kNone
                                                  ? serial_port_base::flow_control::none
                                              : settings.flow == FlowControl::kHardware
                                                  ? serial_port_base::flow_control::hardware
                                                  : serial_port_base::flow_control::software),
               device, "flow control");
  }

  std::string lost_message() const {
    std::string m = "lost " + settings.device + ": " + lost_reason;
    if (settings.reconnect_s > 0)
      m += "; re-opening it for " + seconds_text(settings.reconnect_s) + " s failed: " + last_error;
    return m;
  }

  void mark_lost(const std::string& reason) {
    error_code ignored;
    port.close(ignored);
    lost = true;
    lost_reason = reason;
    last_error = reason;
    line.lost(settings.device + ": " + reason);
  }

  // While lost: one re-open attempt; throws once reconnect_s has passed. A failed attempt waits
  // out at most `budget` (50 ms at most) so that a caller's loop does not spin.
  bool reopen(Clock::duration budget) {
    if (line.since_lost() >= std::chrono::duration<double>(settings.reconnect_s))
      throw LinkError(lost_message());
    try {
      open();
    } catch (const LinkError& e) {
      last_error = e.what();
      std::this_thread::sleep_for(std::min(budget, Clock::duration(std::chrono::milliseconds(50))));
      return false;
    }
    lost = false;
    line.restored(settings.device + " re-opened");
    return true;
  }
};

SerialLink::SerialLink(const SerialSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->spec = to_string(LinkSpec{settings});
  impl_->open();
}

SerialLink::~SerialLink() { close(); }

ReadResult SerialLink::read_some(std::span<std::uint8_t> buffer,
                                 std::chrono::milliseconds timeout) {
  if (impl_->closed) throw LinkError(impl_->settings.device + ": link is closed");
  if (impl_->lost && !impl_->reopen(timeout)) return {0, Clock::now()};
  auto& port = impl_->port;
  const auto r = detail::run_with_timeout(
      impl_->io, impl_->timer, timeout,
      [&](auto handler) {
        port.async_read_some(asio::buffer(buffer.data(), buffer.size()), handler);
      },
      [&] {
        error_code ignored;
        port.cancel(ignored);
      });
  if (r.size > 0) {
    impl_->line.delivered(r.size);
    return {r.size, r.done_at};
  }
  if (r.timed_out || r.ec == asio::error::operation_aborted) return {0, Clock::now()};
  // A vanished device reads EIO (USB adapter unplugged, pty master closed) or end of file.
  impl_->mark_lost((r.ec == asio::error::eof ? std::string("end of file") : r.ec.message()) +
                   " (device disconnected?)");
  if (impl_->settings.reconnect_s <= 0) throw LinkError(impl_->lost_message());
  return {0, Clock::now()};
}

void SerialLink::write(std::span<const std::uint8_t> bytes) {
  if (impl_->closed) throw LinkError(impl_->settings.device + ": link is closed");
  if (impl_->lost)
    throw LinkError("write to " + impl_->settings.device + " failed: the device is lost (" +
                    impl_->lost_reason + ")");
  auto& port = impl_->port;
  const auto r = detail::run_with_timeout(
      impl_->io, impl_->timer, kWriteTimeout,
      [&](auto handler) {
        asio::async_write(port, asio::buffer(bytes.data(), bytes.size()), handler);
      },
      [&] {
        error_code ignored;
        port.cancel(ignored);
      });
  if (r.timed_out) {
    throw LinkError("write to " + impl_->settings.device + " timed out after " +
                    std::to_string(kWriteTimeout.count()) + " ms (flow control holding it?)");
  }
  if (r.ec) throw LinkError("write to " + impl_->settings.device + " failed: " + r.ec.message());
}

void SerialLink::close() noexcept {
  if (!impl_) return;
  error_code ignored;
  impl_->closed = true;
  if (impl_->port.is_open()) impl_->port.close(ignored);
}

std::string SerialLink::description() const { return impl_->spec; }

LinkCounters SerialLink::counters() const { return impl_->line.counters(); }
std::vector<LinkEvent> SerialLink::take_events() { return impl_->line.take(); }

}  // namespace hilt::rins_io
