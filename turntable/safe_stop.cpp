#include "turntable/safe_stop.hpp"

#include <spdlog/spdlog.h>

#include <exception>

namespace hilt::turntable {

SafeStopGuard::SafeStopGuard(Turntable& table, std::string context,
                             std::function<void()> also_stop) noexcept
    : table_(table),
      context_(std::move(context)),
      also_stop_(std::move(also_stop)),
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
  if (!also_stop_) return;
  try {
    also_stop_();
  } catch (const std::exception& e) {
    try {
      spdlog::error("safe stop ({}): {}", reason, e.what());
    } catch (...) {
    }
  }
}

void SafeStopGuard::release() noexcept {
  if (done_) return;
  done_ = true;
  try {
    spdlog::warn("turntable: left as it is at the end of {} (released)", context_);
  } catch (...) {
  }
}

}  // namespace hilt::turntable
