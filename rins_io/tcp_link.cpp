#include "rins_io/tcp_link.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <cstdio>
#include <thread>

#include "rins_io/asio_timed.hpp"
#include "rins_io/line_events.hpp"

namespace hilt::rins_io {

namespace asio = boost::asio;
using asio::ip::tcp;
using boost::system::error_code;
using Clock = std::chrono::steady_clock;

namespace {
std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", s);
  return buf;
}
}  // namespace

struct TcpLink::Impl {
  TcpSettings settings;
  std::string spec;
  asio::io_context io;
  tcp::socket socket{io};
  asio::steady_timer timer{io};
  bool connected = false;
  bool closed = false;
  int reconnects = 0;
  std::uint64_t bytes_this_connection = 0;
  int connects_without_data = 0;  // connections made since the last byte arrived
  Clock::time_point lost_at{};
  std::string lost_reason;
  std::string last_error;
  detail::LineEvents line;

  // One connection attempt bounded by `timeout`; false with last_error set on failure.
  bool try_connect(Clock::duration timeout) {
    error_code ec;
    tcp::resolver resolver(io);
    const auto endpoints = resolver.resolve(settings.host, std::to_string(settings.port), ec);
    if (ec) {
      last_error = ec.message();
      return false;
    }
    socket.close(ec);
    const auto r = detail::run_with_timeout(
        io, timer, timeout,
        [&](auto handler) {
          asio::async_connect(
              socket, endpoints,
              [handler](const error_code& e, const tcp::endpoint&) mutable { handler(e, 0); });
        },
        [&] { socket.close(ec); });
    if (r.timed_out || r.ec) {
      last_error = r.timed_out ? "timed out" : r.ec.message();
      socket.close(ec);
      return false;
    }
    socket.set_option(tcp::no_delay(true), ec);
    connected = true;
    bytes_this_connection = 0;
    ++connects_without_data;
    return true;
  }

  // A reconnection that the server accepts and closes again before its first byte, like the
  // connection before it, is a device server that takes one host at a time refusing this one
  // (docs/rins-link.md): its loss does not restart the reconnect window, so hilt gives up after
  // reconnect_s instead of connecting and being closed for ever. (One such close alone may be a
  // server going away: its port then refuses the reconnection.)
  void mark_lost(const std::string& reason, bool peer_closed = false) {
    error_code ignored;
    socket.close(ignored);
    connected = false;
    const bool refused = peer_closed && bytes_this_connection == 0 && connects_without_data >= 2;
    if (!refused) lost_at = Clock::now();
    lost_reason = refused ? "the unit's line " + spec +
                                " is in use by another host (the server accepts a connection and "
                                "closes it before sending a byte: one host at a time)"
                          : reason;
    line.lost(spec + ": " + lost_reason);
  }

  // While lost: one reconnection attempt within `budget`; throws once reconnect_s has passed.
  bool reconnect(Clock::duration budget) {
    const auto window = std::chrono::duration<double>(settings.reconnect_s);
    if (Clock::now() - lost_at >= window) {
      if (lost_reason.starts_with("the unit's line")) throw LinkError(lost_reason);
      throw LinkError("lost " + spec + ": " + lost_reason +
                      (settings.reconnect_s > 0
                           ? "; reconnecting for " + seconds_text(settings.reconnect_s) +
                                 " s failed: " + last_error
                           : std::string()));
    }
    const auto connect_timeout = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(settings.connect_timeout_s));
    const auto start = Clock::now();
    if (try_connect(std::min(budget, connect_timeout))) {
      ++reconnects;
      line.restored(spec + " reconnected");
      return true;
    }
    // Refused at once: wait out the budget so that a caller's loop does not spin.
    const auto left = budget - (Clock::now() - start);
    if (left > Clock::duration::zero())
      std::this_thread::sleep_for(std::min(left, Clock::duration(std::chrono::milliseconds(200))));
    return false;
  }
};

TcpLink::TcpLink(const TcpSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings = settings;
  impl_->spec = "tcp:" + settings.host + ":" + std::to_string(settings.port);
  const auto timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(settings.connect_timeout_s));
  if (!impl_->try_connect(timeout)) {
    throw LinkError("cannot connect to " + impl_->spec + ": " + impl_->last_error);
  }
}

TcpLink::~TcpLink() { close(); }

ReadResult TcpLink::read_some(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) {
  if (impl_->closed) throw LinkError(impl_->spec + ": link is closed");
  const auto deadline = Clock::now() + timeout;
  if (!impl_->connected) {
    if (!impl_->reconnect(timeout)) return {0, Clock::now()};
  }
  auto& socket = impl_->socket;
  const auto r = detail::run_with_timeout(
      impl_->io, impl_->timer, std::max(deadline - Clock::now(), Clock::duration::zero()),
      [&](auto handler) {
        socket.async_read_some(asio::buffer(buffer.data(), buffer.size()), handler);
      },
      [&] {
        error_code ignored;
        socket.cancel(ignored);
      });
  if (r.size > 0) {
    impl_->bytes_this_connection += r.size;
    impl_->connects_without_data = 0;
    impl_->line.delivered(r.size);
    return {r.size, r.done_at};
  }
  if (r.timed_out || r.ec == asio::error::operation_aborted) return {0, Clock::now()};
  impl_->mark_lost(r.ec == asio::error::eof ? "connection closed by peer" : r.ec.message(),
                   r.ec == asio::error::eof || r.ec == asio::error::connection_reset);
  if (impl_->settings.reconnect_s <= 0) impl_->reconnect(Clock::duration::zero());  // throws
  return {0, Clock::now()};
}

void TcpLink::write(std::span<const std::uint8_t> bytes) {
  if (impl_->closed) throw LinkError(impl_->spec + ": link is closed");
  if (!impl_->connected && !impl_->reconnect(std::chrono::milliseconds(
                               static_cast<int>(impl_->settings.connect_timeout_s * 1000)))) {
    throw LinkError("write to " + impl_->spec + " failed: not connected (" + impl_->lost_reason +
                    "; reconnect: " + impl_->last_error + ")");
  }
  auto& socket = impl_->socket;
  const auto r = detail::run_with_timeout(
      impl_->io, impl_->timer, kWriteTimeout,
      [&](auto handler) {
        asio::async_write(socket, asio::buffer(bytes.data(), bytes.size()), handler);
      },
      [&] {
        error_code ignored;
        socket.cancel(ignored);
      });
  if (r.timed_out || r.ec) {
    const std::string why = r.timed_out ? "timed out" : r.ec.message();
    impl_->mark_lost(why);
    throw LinkError("write to " + impl_->spec + " failed: " + why);
  }
}

void TcpLink::close() noexcept {
  if (!impl_) return;
  error_code ignored;
  impl_->socket.close(ignored);
  impl_->connected = false;
  impl_->closed = true;
}

std::string TcpLink::description() const { return to_string(LinkSpec{impl_->settings}); }
int TcpLink::reconnects() const noexcept { return impl_->reconnects; }
bool TcpLink::connected() const noexcept { return impl_->connected; }

LinkCounters TcpLink::counters() const { return impl_->line.counters(); }
std::vector<LinkEvent> TcpLink::take_events() { return impl_->line.take(); }

}  // namespace hilt::rins_io
