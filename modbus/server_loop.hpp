#pragma once
// The transport of a simulated Modbus device (hilt sim's turntable and unit): a libmodbus context
// listening on TCP or serving an RTU line, and the thread that receives each request and hands it
// to the device. The device owns the register semantics and the drills; the loop knows nothing of
// registers, and the device nothing of sockets.
#include <modbus/modbus.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "modbus/handle.hpp"

namespace hilt::modbus {

// What the loop serves. Every call comes from the loop's thread.
class ServedDevice {
 public:
  virtual ~ServedDevice() = default;
  // One request (an ADU of `length` bytes); answer it on `ctx` (modbus_reply,
  // modbus_reply_exception) or not at all.
  virtual void handle(modbus_t* ctx, const std::uint8_t* query, int length) = 0;
  // Once per turn of the loop (at least every tick), requests or not.
  virtual void tick() {}
  // Rebooting: on TCP nothing is accepted, read or answered; on RTU what arrives is lost.
  virtual bool down() const { return false; }
};

struct ServerLoopOptions {
  long tick_us = 10'000;  // the longest wait for a request between two ticks
  // A terminal server in TCP-server mode with one connection: a second host is accepted and closed
  // at once (it reads a closed connection before any reply) and the first keeps its device.
  bool one_host = false;
  std::string name;  // "sim unit", for the log line of a refused host
};

class ServerLoop {
 public:
  ServerLoop(ServedDevice& device, ServerLoopOptions options);
  ~ServerLoop();
  ServerLoop(const ServerLoop&) = delete;
  ServerLoop& operator=(const ServerLoop&) = delete;

  // Listens on address:port (0: any free port) and starts serving; returns the bound port.
  // hilt::Error naming `what` (the option or server) when it cannot listen. unit_id >= 0: the
  // context's unit id (as the RTU one), else libmodbus' default.
  int start_tcp(const std::string& address, int port, int backlog, const std::string& what,
                int unit_id = -1);
  // Serves the RTU line on `fd` (a pty master or a socket pair; the caller keeps it) as `unit_id`.
  void start_rtu(int fd, int unit_id, const std::string& what);
  // Stops the thread and closes every connection and the listening socket (not an RTU fd).
  void stop() noexcept;

  // The reboot drill, from the device's tick: the connected hosts are reset (RST), or, half-open,
  // left silent (never read again) until reset_silent_hosts().
  void drop_hosts(bool half_open);
  void reset_silent_hosts();

 private:
  void serve_tcp();
  void serve_rtu();
  void accept_host();

  ServedDevice& device_;
  ServerLoopOptions options_;
  Context ctx_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int listen_fd_ = -1;
  int rtu_fd_ = -1;
  std::string endpoint_;
  std::vector<int> hosts_;         // connected TCP hosts, read by the loop
  std::vector<int> silent_hosts_;  // half-open after a reboot: never read, never answered
};

}  // namespace hilt::modbus
