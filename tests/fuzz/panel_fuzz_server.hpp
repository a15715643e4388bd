#pragma once
// The operator panel's real server (PanelServer: Beast HTTP and WebSocket, the access checks, the
// Api) on 127.0.0.1 and a free port, started once per fuzzing process over the built-in simulated
// station and a temporary database, with a client (its cookie and CSRF token) known. A fuzz input
// is sent over a real loopback connection; @HOST@, @COOKIE@ and @CSRF@ in it stand for this
// server's Host, the client's cookie and its CSRF token, so that the fuzzer gets past the access
// checks into the handlers behind them.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "harness/panel/panel_server.hpp"

namespace hilt::fuzz {

inline void fail(const char* what) {
  std::fprintf(stderr, "%s\n", what);
  std::abort();
}

// A blocking connect that a signal interrupts (libFuzzer's -timeout alarm every second) goes on in
// the kernel: wait for it to finish rather than take EINTR for a refusal. A refusal names errno.
inline int connect_to(std::uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  int error = 0;
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    error = errno;
    if (error == EINTR || error == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      int ready = 0;
      while ((ready = ::poll(&p, 1, 10'000)) < 0 && errno == EINTR) {
      }
      socklen_t length = sizeof error;
      if (ready == 1)
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
      else
        error = ETIMEDOUT;
    }
  }
  if (error != 0) {
    std::fprintf(stderr, "connect to 127.0.0.1:%u: %s\n", port, std::strerror(error));
    fail("cannot connect to the panel");
  }
  return fd;
}

inline void send_all(int fd, const std::string& bytes) {
  std::size_t at = 0;
  while (at < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the server closed early (a refusal): what it said is still read
    at += static_cast<std::size_t>(n);
  }
}

// Everything the server sends until it closes; a server that neither answers nor closes within
// 10 s after the input ended is a hang.
inline std::string read_to_end(int fd) {
  std::string out;
  char buf[65536];
  while (true) {
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, 10000);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) fail("the panel neither answered nor closed within 10 s: a hang");
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return out;
    out.append(buf, static_cast<std::size_t>(n));
  }
}

// One HTTP exchange as a script would do it; the response's text.
inline std::string exchange(std::uint16_t port, const std::string& request) {
  const int fd = connect_to(port);
  send_all(fd, request);
  ::shutdown(fd, SHUT_WR);
  std::string response = read_to_end(fd);
  ::close(fd);
  return response;
}

class PanelUnderFuzz {
 public:
  static PanelUnderFuzz& get() {
    static PanelUnderFuzz* panel = new PanelUnderFuzz();  // lives until the process ends
    return *panel;
  }

  std::uint16_t port() const { return server_->port(); }

  // `input` with the placeholders filled in.
  std::string fill(std::string input) const {
    replace(input, "@HOST@", host_);
    replace(input, "@COOKIE@", cookie_);
    replace(input, "@CSRF@", csrf_);
    return input;
  }
  const std::string& host() const { return host_; }
  const std::string& cookie() const { return cookie_; }

 private:
  PanelUnderFuzz() {
    char pattern[] = "/tmp/hilt-panel-fuzz-XXXXXX";
    if (!::mkdtemp(pattern)) fail("mkdtemp");
    panel::PanelSetup setup;
    setup.station = station::default_sim_station();
    setup.db_path = std::filesystem::path(pattern) / "hilt.db";
    setup.stop_signal = &no_signal_;
    panel::ServerOptions options;
    options.port = 0;
    server_ = std::make_unique<panel::PanelServer>(setup, options);
    host_ = "127.0.0.1:" + std::to_string(server_->port());
    thread_ = std::thread([this] { server_->run(); });
    const std::string page = exchange(port(), "GET / HTTP/1.1\r\nHost: " + host_ + "\r\n\r\n");
    const std::size_t at = page.find("Set-Cookie: ");
    if (at == std::string::npos) fail("the panel set no client cookie");
    cookie_ = page.substr(at + 12, page.find(';', at) - at - 12);
    const std::string session =
        exchange(port(), "GET /api/session HTTP/1.1\r\nHost: " + host_ + "\r\nCookie: " + cookie_ +
                             "\r\nConnection: close\r\n\r\n");
    const std::size_t body = session.find("\r\n\r\n");
    csrf_ = nlohmann::json::parse(session.substr(body + 4)).at("csrf").get<std::string>();
  }

  static void replace(std::string& text, const std::string& what, const std::string& with) {
    for (std::size_t at = text.find(what); at != std::string::npos;
         at = text.find(what, at + with.size()))
      text.replace(at, what.size(), with);
  }

  std::atomic<int> no_signal_{0};
  std::unique_ptr<panel::PanelServer> server_;
  std::thread thread_;
  std::string host_, cookie_, csrf_;
};

// Every 256 inputs: a fixed request is still answered (a panel that stopped serving is a failure).
inline void check_still_serving(const PanelUnderFuzz& panel) {
  static unsigned n = 0;
  if (++n % 256 == 0 && exchange(panel.port(), "GET /api/state HTTP/1.1\r\nHost: " + panel.host() +
                                                   "\r\nConnection: close\r\n\r\n")
                                .rfind("HTTP/1.1 ", 0) != 0)
    fail("the panel stopped answering");
}

}  // namespace hilt::fuzz
