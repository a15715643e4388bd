#pragma once
// One libmodbus client context with hilt's careful use of it: opened from an Endpoint, a response
// timeout per request, retries, and one recovery policy after a failed request, with statistics.
// The turntable client (turntable/modbus_turntable.cpp) and the unit link
// (rins_io/modbus_unit_link.cpp) both use it.
//
// Threading: none of its own and not thread-safe; one thread owns a Client (the turntable's I/O
// thread, the capture loop).
//
// Failure model: a request that fails (timeout, reset, bad CRC, a reply with the wrong transaction
// id) leaves the context recovered before the next one:
//  - TCP, Recovery::kReconnect: the connection is closed and the next request reconnects. A reply
//    that arrives after the timeout would otherwise stay in the socket and be read as the answer
//    to the next request (libmodbus only reports the transaction id mismatch, for good).
//  - RTU (and TCP with Recovery::kDrain): the input is flushed, then read and discarded until the
//    line has been silent for `drain_silence_s` (bounded by the response timeout), so a late reply
//    is not taken for the next request's. RTU has no transaction id: a caller that can check a
//    reply against its request (an echoed counter, a block size) should still do so.
//  - RTU with a resync register: instead of that long silence, a write of a fresh value to the
//    register (FC 6, whose answer echoes register and value, so no earlier late answer can pass
//    for it) until the echo comes back: a half-duplex server answers in order, so the line is
//    then in step. The turntable writes its heartbeat this way, which also feeds the
//    controller's watchdog while a request is being recovered (waiting a response timeout of
//    silence outlasted a 1 s watchdog).
// A Modbus exception answer is the server's word, not a link fault: it is never retried.
// TCP connections use keepalive and TCP_USER_TIMEOUT so that a peer that vanished (cable pulled)
// is noticed within seconds instead of hanging on the kernel's retransmission timer.
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>

#include "modbus/endpoint.hpp"
#include "modbus/error.hpp"
#include "modbus/handle.hpp"

namespace hilt::modbus {

enum class Recovery { kReconnect, kDrain };

struct ClientOptions {
  Endpoint endpoint;
  int unit_id = 1;
  double response_timeout_s = 0.5;
  int retries = 2;  // attempts after the first one (transact())
  Recovery tcp_recovery = Recovery::kReconnect;
  double drain_silence_s = 0.0;                 // 0: flush only (no wait for silence)
  double tcp_user_timeout_s = 5.0;              // unacknowledged data: the peer is gone
  std::string log_name = "modbus";              // prefix of its debug log lines
  int resync_register = -1;                     // RTU: see above; -1: drain only
  std::function<std::uint16_t()> resync_value;  // the next value to write there
};

struct ClientStats {
  std::uint64_t requests = 0;    // attempts made
  std::uint64_t failures = 0;    // attempts that failed on the link (timeout, reset, bad reply)
  std::uint64_t exceptions = 0;  // attempts answered with a Modbus exception
  std::uint64_t connects = 0;    // successful connections (the first one included)
  std::uint64_t recoveries = 0;  // reconnections or drains after a failure
  std::uint64_t bytes_drained = 0;
  std::uint64_t resyncs = 0;        // RTU recoveries ended by the resync register's echo
  std::uint64_t stale_replies = 0;  // answers to earlier requests met while resyncing
};

class Client {
 public:
  // Validates the options (InputError); connects lazily.
  explicit Client(ClientOptions options);
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Connects when not connected; false with `errnum` set when it cannot.
  bool try_connect(int& errnum) noexcept;
  // After a failed request: reconnect (TCP, kReconnect) or flush and drain (see above).
  void recover() noexcept;
  void close() noexcept;

  // One attempt of `op(modbus_t*)` (a libmodbus call returning -1 on failure), connecting first
  // when needed. True when it succeeded; else false with `errnum`, and the context recovered
  // unless the server answered an exception.
  template <class Op>
  bool attempt(Op op, int& errnum) noexcept {
    if (!connected_ && !try_connect(errnum)) return false;
    ++stats_.requests;
    if (op(ctx_.get()) != -1) {
      answered_ = true;
      closed_unanswered_ = false;
      return true;
    }
    errnum = errno;
    if (exception_code(errnum) != 0) {
      answered_ = true;
      ++stats_.exceptions;
      return false;
    }
    closed_unanswered_ = (errnum == ECONNRESET || errnum == EPIPE) && !answered_;
    ++stats_.failures;
    recover();
    return false;
  }

  // `op` with up to `retries` further attempts; throws ModbusError "WHAT (register A): ..." at
  // once for an exception answer, else after the last attempt with the attempts, the timeout
  // and the endpoint.
  template <class Op>
  void transact(const std::string& what, int address, Op op) {
    int errnum = 0;
    const int attempts = options_.retries + 1;
    for (int n = 1; n <= attempts; ++n) {
      if (attempt(op, errnum)) return;
      if (exception_code(errnum) != 0) throw_exception(what, address, errnum);
      log_failed_attempt(what, address, n, attempts, errnum);
    }
    throw_failed(what, address, errnum, attempts);
  }

  // transact(), with "busy" (exception 6: the server is booting or occupied) asked again every
  // kBusyRetryEvery for `busy_for_s`, calling `on_busy()` at each busy answer; then the busy
  // exception is thrown like any other.
  template <class Op, class OnBusy>
  void transact_through_busy(const std::string& what, int address, Op op, double busy_for_s,
                             OnBusy on_busy) {
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(busy_for_s);
    for (;;) {
      try {
        transact(what, address, op);
        return;
      } catch (const ModbusError& e) {
        if (e.exception_code() != MODBUS_EXCEPTION_SLAVE_OR_SERVER_BUSY ||
            std::chrono::steady_clock::now() >= give_up)
          throw;
        on_busy();
        std::this_thread::sleep_for(kBusyRetryEvery);
      }
    }
  }
  static constexpr std::chrono::milliseconds kBusyRetryEvery{50};

  modbus_t* context() noexcept { return ctx_.get(); }
  bool connected() const noexcept { return connected_; }
  // The last attempt's connection was closed by the server before it answered anything on it:
  // what a server that takes one client at a time does to a second one.
  bool closed_before_answer() const noexcept { return closed_unanswered_; }
  const ClientOptions& options() const noexcept { return options_; }
  const ClientStats& stats() const noexcept { return stats_; }
  // describe(endpoint, unit_id).
  const std::string& description() const noexcept { return description_; }

 private:
  [[noreturn]] void throw_exception(const std::string& what, int address, int errnum) const;
  [[noreturn]] void throw_failed(const std::string& what, int address, int errnum,
                                 int attempts) const;
  void log_failed_attempt(const std::string& what, int address, int n, int attempts,
                          int errnum) const;
  // Flush, then discard what arrives until `silence_s` passes without a byte or `limit` is reached.
  void drain(double silence_s, std::chrono::steady_clock::time_point limit) noexcept;
  bool resync() noexcept;
  static std::chrono::steady_clock::time_point deadline_after(double seconds) noexcept;
  static constexpr double kResyncQuietS = 0.02;
  void set_tcp_options() noexcept;

  ClientOptions options_;
  std::string description_;
  Context ctx_;
  bool connected_ = false;
  bool answered_ = false;  // the server has answered on this connection
  bool closed_unanswered_ = false;
  ClientStats stats_;
};

}  // namespace hilt::modbus
