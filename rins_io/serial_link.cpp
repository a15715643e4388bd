#include "rins_io/serial_link.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>

#include <boost/asio/read.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <cstring>

#include "rins_io/asio_timed.hpp"

namespace hilt::rins {

namespace asio = boost::asio;
using boost::system::error_code;

struct SerialLink::Impl {
  SerialSettings settings;
  std::string spec;
  asio::io_context io;
  asio::serial_port port{io};
  asio::steady_timer timer{io};
};

namespace {

template <class Option>
void set_option(asio::serial_port& port, const Option& option, const std::string& device,
                const std::string& what) {
  error_code ec;
  port.set_option(option, ec);
  if (ec) throw LinkError("cannot configure " + device + " (" + what + "): " + ec.message());
}

}  // namespace

SerialLink::SerialLink(const SerialSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->spec = to_string(LinkSpec{settings});
  const std::string& device = settings.device;
  error_code ec;
  impl_->port.open(device, ec);
  if (ec) {
    std::string message = "cannot open " + device + ": " + ec.message();
    if (ec.value() == EBUSY) message += " (another program has it open)";
    throw LinkError(message);
  }
  // Exclusive use: a second opener gets EBUSY (TIOCEXCL) or fails the lock (root bypasses
  // TIOCEXCL, not flock), instead of two programs splitting the bytes between them.
  const int fd = impl_->port.native_handle();
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    impl_->port.close(ec);
    throw LinkError("cannot open " + device + ": " +
                    (err == EWOULDBLOCK ? std::string("device busy (another program has it open)")
                                        : std::strerror(err)));
  }
  ::ioctl(fd, TIOCEXCL);
  using asio::serial_port_base;
  set_option(impl_->port, serial_port_base::baud_rate(settings.baud), device,
             "baud " + std::to_string(settings.baud));
  set_option(impl_->port, serial_port_base::character_size(8), device, "8 data bits");
  set_option(
      impl_->port,
      serial_port_base::parity(settings.parity == Parity::kNone  ? serial_port_base::parity::none
                               : settings.parity == Parity::kOdd ? serial_port_base::parity::odd
                                                                 : serial_port_base::parity::even),
      device, "parity");
  set_option(impl_->port,
             serial_port_base::stop_bits(settings.stop_bits == StopBits::kOne
                                             ? serial_port_base::stop_bits::one
                                             : serial_port_base::stop_bits::two),
             device, "stop bits");
  set_option(impl_->port,
             serial_port_base::flow_control(settings.flow == FlowControl::kNone
                                                ? serial_port_base::flow_control::none
                                            : settings.flow == FlowControl::kHardware
                                                ? serial_port_base::flow_control::hardware
                                                : serial_port_base::flow_control::software),
             device, "flow control");
}

SerialLink::~SerialLink() { close(); }

ReadResult SerialLink::read_some(std::span<std::uint8_t> buffer,
                                 std::chrono::milliseconds timeout) {
  if (!impl_->port.is_open()) throw LinkError(impl_->settings.device + ": link is closed");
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
  if (r.size > 0) return {r.size, r.done_at};
  if (r.timed_out || r.ec == asio::error::operation_aborted) {
    return {0, std::chrono::steady_clock::now()};
  }
  // A vanished device reads EIO (USB adapter unplugged, pty master closed) or end of file.
  throw LinkError("lost " + impl_->settings.device + ": " +
                  (r.ec == asio::error::eof ? std::string("end of file") : r.ec.message()) +
                  " (device disconnected?)");
}

void SerialLink::write(std::span<const std::uint8_t> bytes) {
  if (!impl_->port.is_open()) throw LinkError(impl_->settings.device + ": link is closed");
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
  error_code ignored;
  if (impl_ && impl_->port.is_open()) impl_->port.close(ignored);
}

std::string SerialLink::description() const { return impl_->spec; }

}  // namespace hilt::rins
