#include "turntable/safe_stop.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <cstring>
#include <exception>
#include <thread>

namespace hilt::turntable {

SafeStopGuard::SafeStopGuard(Turntable& table, std::string context) noexcept
    : table_(table),
      context_(std::move(context)),
      exceptions_at_start_(std::uncaught_exceptions()) {}

SafeStopGuard::~SafeStopGuard() {
  if (done_) return;
  stop_now(std::uncaught_exceptions() > exceptions_at_start_ ? "leaving on an error"
                                                             : "end of " + context_);
}

void SafeStopGuard::stop_now(const std::string& reason) noexcept {
  if (done_) return;
  done_ = true;
  try {
    spdlog::info("turntable: safe stop ({}): stopping all axes and disabling remote control",
                 reason);
  } catch (...) {
  }
  table_.stop_all();
  table_.disable();
}

void SafeStopGuard::release() noexcept {
  if (done_) return;
  done_ = true;
  try {
    spdlog::warn("turntable: left as it is at the end of {} (released)", context_);
  } catch (...) {
  }
}

std::string signal_name(int number) {
  switch (number) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return strsignal(number);
  }
}

class StopSignals::Impl {
 public:
  explicit Impl(std::function<void(int)> on_signal)
      : on_signal_(std::move(on_signal)), signals_(io_, SIGINT, SIGTERM) {
    wait();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~Impl() {
    io_.stop();
    thread_.join();
  }
  void wait() {
    signals_.async_wait([this](const boost::system::error_code& ec, int number) {
      if (ec) return;
      request(number);
      wait();  // a second signal is logged again, the stop is already under way
    });
  }
  void request(int number) noexcept {
    const bool first = signal_.exchange(number) == 0;
    try {
      spdlog::warn("{} received: stopping the turntable{}", signal_name(number),
                   first ? "" : " (again)");
      if (on_signal_) on_signal_(number);
    } catch (const std::exception& e) {
      spdlog::error("stop on signal: {}", e.what());
    }
  }
  std::atomic<int> signal_{0};

 private:
  std::function<void(int)> on_signal_;
  boost::asio::io_context io_;
  boost::asio::signal_set signals_;
  std::thread thread_;
};

StopSignals::StopSignals(std::function<void(int)> on_signal)
    : impl_(std::make_unique<Impl>(std::move(on_signal))) {}
StopSignals::~StopSignals() = default;
bool StopSignals::requested() const noexcept { return impl_->signal_ != 0; }
int StopSignals::signal_number() const noexcept { return impl_->signal_; }
void StopSignals::request(int signal_number) noexcept { impl_->request(signal_number); }
void StopSignals::throw_if_requested() const {
  if (const int n = impl_->signal_; n != 0)
    throw Interrupted(std::string("interrupted by ") + (n == SIGINT    ? "SIGINT"
                                                        : n == SIGTERM ? "SIGTERM"
                                                                       : strsignal(n)));
}

}  // namespace hilt::turntable
