#include "modbus/client.hpp"

#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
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
  answered_ = false;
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
  const bool tcp = options_.endpoint.transport == Transport::kTcp;
  if (tcp && options_.tcp_recovery == Recovery::kReconnect) {
    close();
    return;
  }
  if (!tcp && options_.resync_register >= 0 && resync()) return;
  drain(options_.drain_silence_s, deadline_after(options_.response_timeout_s));
}

void Client::drain(double silence_s, std::chrono::steady_clock::time_point limit) noexcept {
  const int flushed = modbus_flush(ctx_.get());
  if (flushed > 0) stats_.bytes_drained += static_cast<std::uint64_t>(flushed);
  if (!(silence_s > 0)) return;
  const int fd = modbus_get_socket(ctx_.get());
  if (fd < 0) return;
  const int silence_ms = std::max(1, static_cast<int>(std::lround(silence_s * 1e3)));
  while (std::chrono::steady_clock::now() < limit) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, silence_ms) <= 0) return;  // silent (or an error: the next request tells)
    std::uint8_t buffer[512];
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n <= 0) return;
    stats_.bytes_drained += static_cast<std::uint64_t>(n);
  }
}

// Writes fresh values to the resync register until one's echo comes back, within one response
// timeout; false when none did (the caller then drains).
bool Client::resync() noexcept {
  const auto limit = deadline_after(options_.response_timeout_s);
  const auto address = static_cast<std::uint16_t>(options_.resync_register);
  while (std::chrono::steady_clock::now() < limit) {
    drain(kResyncQuietS, limit);  // what is arriving right now: an answer being sent
    const std::uint16_t value = options_.resync_value ? options_.resync_value() : 0;
    const std::uint8_t request[6] = {
        static_cast<std::uint8_t>(options_.unit_id), MODBUS_FC_WRITE_SINGLE_REGISTER,
        static_cast<std::uint8_t>(address >> 8),     static_cast<std::uint8_t>(address & 0xFF),
        static_cast<std::uint8_t>(value >> 8),       static_cast<std::uint8_t>(value & 0xFF)};
    ++stats_.requests;
    if (modbus_send_raw_request(ctx_.get(), request, sizeof request) == -1) return false;
    std::uint8_t reply[MODBUS_RTU_MAX_ADU_LENGTH];
    const int n = modbus_receive_confirmation(ctx_.get(), reply);
    if (n == -1) {
      ++stats_.failures;
      return false;
    }
    if (n >= 6 && std::equal(request, request + 6, reply)) {
      ++stats_.resyncs;
      return true;
    }
    ++stats_.stale_replies;  // an earlier request's answer, now consumed: ask again
  }
  return false;
}

std::chrono::steady_clock::time_point Client::deadline_after(double seconds) noexcept {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(seconds));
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
