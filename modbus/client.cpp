#include "modbus/client.hpp"

#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>

namespace hilt::modbus {

std::string describe(const Endpoint& e, int unit_id) {
  if (e.transport == Transport::kTcp)
    return fmt::format("Modbus TCP {}:{} unit {}", e.host, e.port, unit_id);
  return fmt::format("Modbus RTU {} {} {}{}{} unit {}", e.device, e.baud, e.data_bits, e.parity,
                     e.stop_bits, unit_id);
}

Client::Client(ClientOptions options)
    : options_(std::move(options)), description_(describe(options_.endpoint, options_.unit_id)) {
  if (!(options_.response_timeout_s > 0)) throw InputError("Modbus response timeout must be > 0");
  if (options_.retries < 0) throw InputError("Modbus retries must be >= 0");
}

bool Client::try_connect(int& errnum) noexcept {
  if (!ctx_) {
    const Endpoint& e = options_.endpoint;
    modbus_t* raw = nullptr;
    if (e.transport == Transport::kTcp) {
      const std::string port = std::to_string(e.port);
      raw = modbus_new_tcp_pi(e.host.c_str(), port.c_str());
    } else {
      raw = modbus_new_rtu(e.device.c_str(), e.baud, e.parity, e.data_bits, e.stop_bits);
    }
    if (raw == nullptr) {
      errnum = errno;
      return false;
    }
    ctx_.reset(raw);
    const double t = options_.response_timeout_s;
    const auto sec = static_cast<std::uint32_t>(t);
    const auto usec = static_cast<std::uint32_t>(std::lround((t - sec) * 1e6));
    modbus_set_response_timeout(ctx_.get(), sec, usec);
    modbus_set_byte_timeout(ctx_.get(), sec, usec);
    modbus_set_error_recovery(ctx_.get(), MODBUS_ERROR_RECOVERY_NONE);
    modbus_set_slave(ctx_.get(), options_.unit_id);
  }
  if (modbus_connect(ctx_.get()) == -1) {
    // libmodbus 3.1.6 leaves EINPROGRESS when the TCP connect times out.
    errnum = errno == EINPROGRESS ? ETIMEDOUT : errno;
    modbus_close(ctx_.get());
    return false;
  }
  if (options_.endpoint.transport == Transport::kTcp) set_tcp_options();
  connected_ = true;
  ++stats_.connects;
  return true;
}

void Client::set_tcp_options() noexcept {
  const int fd = modbus_get_socket(ctx_.get());
  const int on = 1, idle_s = 2, interval_s = 1, probes = 3;
  const unsigned user_timeout_ms =
      static_cast<unsigned>(std::lround(options_.tcp_user_timeout_s * 1000));
  ::setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &on, sizeof on);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle_s, sizeof idle_s);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &interval_s, sizeof interval_s);
  ::setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &probes, sizeof probes);
  ::setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &user_timeout_ms, sizeof user_timeout_ms);
}

void Client::recover() noexcept {
  if (!ctx_) return;
  ++stats_.recoveries;
  if (options_.endpoint.transport == Transport::kTcp &&
      options_.tcp_recovery == Recovery::kReconnect) {
    close();
    return;
  }
  drain();
}

// Flush, then discard what arrives until `drain_silence_s` passes without a byte (at most one
// response timeout in all).
void Client::drain() noexcept {
  const int flushed = modbus_flush(ctx_.get());
  if (flushed > 0) stats_.bytes_drained += static_cast<std::uint64_t>(flushed);
  if (!(options_.drain_silence_s > 0)) return;
  const int fd = modbus_get_socket(ctx_.get());
  if (fd < 0) return;
  using Clock = std::chrono::steady_clock;
  const auto limit = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options_.response_timeout_s));
  const int silence_ms = std::max(1, static_cast<int>(std::lround(options_.drain_silence_s * 1e3)));
  while (Clock::now() < limit) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, silence_ms) <= 0) return;  // silent (or an error: the next request tells)
    std::uint8_t buffer[512];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) return;
    stats_.bytes_drained += static_cast<std::uint64_t>(n);
  }
}

void Client::close() noexcept {
  if (ctx_) modbus_close(ctx_.get());
  connected_ = false;
}

void Client::throw_exception(const std::string& what, int address, int errnum) const {
  throw ModbusError(fmt::format("{} (register {}): {}", what, address, error_text(errnum)), address,
                    errnum, exception_code(errnum));
}

void Client::throw_failed(const std::string& what, int address, int errnum, int attempts) const {
  throw ModbusError(
      fmt::format("{} (register {}): {} (after {} attempt{}, response timeout {} ms, {})", what,
                  address, error_text(errnum), attempts, attempts == 1 ? "" : "s",
                  std::lround(options_.response_timeout_s * 1000), description_),
      address, errnum, 0);
}

void Client::log_failed_attempt(const std::string& what, int address, int n, int attempts,
                                int errnum) const {
  spdlog::debug("{}: {} (register {}) attempt {}/{} failed: {}", options_.log_name, what, address,
                n, attempts, error_text(errnum));
}

}  // namespace hilt::modbus
