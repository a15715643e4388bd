#pragma once
// `hilt serve`'s server: Boost.Beast HTTP and WebSocket on one Asio thread. Every request passes
// the access checks (access.hpp); /api/... and /runs/... go to the Api, everything else to the
// compiled-in assets; /ws is the live state pushed to every browser (at most every
// push_interval_s, at once when a step starts or ends, a prompt opens or the run ends).
#include <cstdint>
#include <memory>
#include <string>

#include "harness/panel/access.hpp"
#include "harness/panel/station_panel.hpp"

namespace hilt::panel {

struct ServerOptions {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 8080;  // 0: a free port (tests)
  AccessPolicy access;
  double push_interval_s = 0.1;
  std::size_t max_connections = 256;
};

class PanelServer {
 public:
  // Opens the database (interrupted runs marked) and binds; throws InputError naming the address
  // when it cannot.
  PanelServer(PanelSetup setup, ServerOptions options);
  ~PanelServer();
  PanelServer(const PanelServer&) = delete;
  PanelServer& operator=(const PanelServer&) = delete;

  std::uint16_t port() const noexcept;
  // "http://127.0.0.1:8080/"
  std::string url() const;
  // Serves on the calling thread until stop(), or until a stop signal (setup.stop_signal) has
  // come and the run it aborted has ended.
  void run();
  // From any thread.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// True for 127.0.0.0/8 and ::1 (a name is resolved first: "localhost").
bool is_loopback_address(const std::string& address);

}  // namespace hilt::panel
