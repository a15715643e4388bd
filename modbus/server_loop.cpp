#include "modbus/server_loop.hpp"

#include <netinet/in.h>
#include <spdlog/spdlog.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>

#include "core/error.hpp"

namespace hilt::modbus {
namespace {

// Closes a socket with an RST (SO_LINGER 0), as a rebooting device's stack does.
void reset_connection(int fd) {
  const linger hard{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
  ::close(fd);
}

}  // namespace

ServerLoop::ServerLoop(ServedDevice& device, ServerLoopOptions options)
    : device_(device), options_(std::move(options)) {}

ServerLoop::~ServerLoop() { stop(); }

int ServerLoop::start_tcp(const std::string& address, int port, int backlog,
                          const std::string& what, int unit_id) {
  ctx_.reset(modbus_new_tcp(address.c_str(), port));
  if (!ctx_)
    throw Error(what + ": " + address + ":" + std::to_string(port) + ": " + modbus_strerror(errno));
  listen_fd_ = modbus_tcp_listen(ctx_.get(), backlog);
  if (listen_fd_ == -1)
    throw Error(what + ": cannot listen on " + address + ":" + std::to_string(port) + ": " +
                modbus_strerror(errno));
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&bound), &length);
  const int bound_port = ntohs(bound.sin_port);
  endpoint_ = address + ":" + std::to_string(bound_port);
  if (unit_id >= 0) modbus_set_slave(ctx_.get(), unit_id);
  thread_ = std::thread([this] { serve_tcp(); });
  return bound_port;
}

void ServerLoop::start_rtu(int fd, int unit_id, const std::string& what) {
  // The line is the caller's fd: the device name and the baud rate are never used.
  ctx_.reset(modbus_new_rtu("/dev/null", 19200, 'E', 8, 1));
  if (!ctx_) throw Error(what + ": RTU context: " + modbus_strerror(errno));
  modbus_set_slave(ctx_.get(), unit_id);
  modbus_set_socket(ctx_.get(), fd);
  rtu_fd_ = fd;
  thread_ = std::thread([this] { serve_rtu(); });
}

void ServerLoop::stop() noexcept {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  for (int fd : hosts_) {
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
  }
  hosts_.clear();
  for (int fd : silent_hosts_) ::close(fd);
  silent_hosts_.clear();
  if (listen_fd_ != -1) ::close(listen_fd_);
  listen_fd_ = -1;
  if (ctx_) modbus_set_socket(ctx_.get(), -1);  // the fds were ours (or the caller's), not its
  ctx_.reset();
}

void ServerLoop::drop_hosts(bool half_open) {
  if (half_open)
    silent_hosts_.insert(silent_hosts_.end(), hosts_.begin(), hosts_.end());
  else
    for (int fd : hosts_) reset_connection(fd);
  hosts_.clear();
}

void ServerLoop::reset_silent_hosts() {
  for (int fd : silent_hosts_) reset_connection(fd);
  silent_hosts_.clear();
}

void ServerLoop::serve_tcp() {
  while (!stop_) {
    if (device_.down()) {
      std::this_thread::sleep_for(std::chrono::microseconds(options_.tick_us));
      device_.tick();
      continue;
    }
    fd_set set;
    FD_ZERO(&set);
    FD_SET(listen_fd_, &set);
    int max_fd = listen_fd_;
    for (int fd : hosts_) {
      FD_SET(fd, &set);
      max_fd = std::max(max_fd, fd);
    }
    timeval tv{0, options_.tick_us};
    const int ready = ::select(max_fd + 1, &set, nullptr, nullptr, &tv);
    device_.tick();
    if (ready <= 0 || device_.down()) continue;
    for (auto it = hosts_.begin(); it != hosts_.end();) {
      if (!FD_ISSET(*it, &set)) {
        ++it;
        continue;
      }
      modbus_set_socket(ctx_.get(), *it);
      std::array<std::uint8_t, MODBUS_TCP_MAX_ADU_LENGTH> query{};
      const int length = modbus_receive(ctx_.get(), query.data());
      if (length == -1) {  // the host closed (or sent garbage): drop the connection
        ::close(*it);
        it = hosts_.erase(it);
        continue;
      }
      // The device's handle may reboot it and drop the hosts: the iterator is then stale.
      if (length > 0) {
        const std::size_t before = hosts_.size();
        device_.handle(ctx_.get(), query.data(), length);
        if (hosts_.size() != before) break;
      }
      ++it;
    }
    // After the hosts: one that closed is gone before a new one is turned away.
    if (FD_ISSET(listen_fd_, &set)) accept_host();
  }
}

void ServerLoop::accept_host() {
  const int fd = ::accept(listen_fd_, nullptr, nullptr);
  if (fd == -1) return;
  if (options_.one_host && !hosts_.empty()) {
    spdlog::warn("{}: a second Modbus host on {} refused: the line is in use", options_.name,
                 endpoint_);
    ::close(fd);
    return;
  }
  hosts_.push_back(fd);
}

void ServerLoop::serve_rtu() {
  while (!stop_) {
    fd_set set;
    FD_ZERO(&set);
    FD_SET(rtu_fd_, &set);
    timeval tv{0, options_.tick_us};
    const int ready = ::select(rtu_fd_ + 1, &set, nullptr, nullptr, &tv);
    device_.tick();
    if (ready <= 0) continue;
    if (device_.down()) {  // rebooting: what arrives is lost
      modbus_flush(ctx_.get());
      continue;
    }
    std::array<std::uint8_t, MODBUS_RTU_MAX_ADU_LENGTH> query{};
    const int length = modbus_receive(ctx_.get(), query.data());
    if (length > 0) device_.handle(ctx_.get(), query.data(), length);
    if (length == -1) modbus_flush(ctx_.get());  // bad CRC or a partial frame: resynchronise
  }
}

}  // namespace hilt::modbus
