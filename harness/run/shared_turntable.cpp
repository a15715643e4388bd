#include "harness/run/shared_turntable.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "core/error.hpp"

namespace hilt::run {

namespace {
double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

class SharedTurntable::Handle final : public turntable::Turntable {
 public:
  Handle(SharedTurntable& shared, int run) : s_(shared), run_(static_cast<std::size_t>(run)) {}

  // (Defined first: the calls below deduce its type.) One call to the real table at a time; a
  // failure of the table is every run's.
  template <class F>
  decltype(auto) locked(F&& f) {
    const std::lock_guard<std::mutex> lock(s_.mutex_);
    if (!s_.failure_.empty()) throw Error("the turntable failed: " + s_.failure_);
    if (s_.stopped_) throw Error("the turntable was stopped: the batch has ended");
    try {
      return f();
    } catch (const std::exception& e) {
      s_.failure_ = e.what();
      throw;
    }
  }

  void connect() override {
    locked([&] {
      if (s_.connected_) return;
      s_.table_->connect();
      s_.connected_ = true;
    });
  }
  turntable::Identity identify() override {
    return locked([&] {
      if (!s_.identity_) s_.identity_ = s_.table_->identify();
      return *s_.identity_;
    });
  }
  void enable() override {
    locked([&] {
      if (s_.enabled_) return;
      s_.table_->enable();
      s_.enabled_ = true;
    });
  }
  void disable() noexcept override { let_go(); }
  void stop_all() noexcept override { let_go(); }
  void move_to(turntable::Axis axis, double position_deg, double max_rate_dps,
               double accel_dps2) override {
    locked([&] {
      s_.last_target_.reset();  // one axis moved: the next whole move is commanded again
      s_.table_->move_to(axis, position_deg, max_rate_dps, accel_dps2);
    });
  }
  void move_axes(const std::array<double, turntable::kAxisCount>& positions_deg,
                 const std::array<double, turntable::kAxisCount>& max_rate_dps,
                 const std::array<double, turntable::kAxisCount>& accel_dps2) override {
    locked([&] {
      if (s_.last_target_ == positions_deg) return;  // another run of the batch asked for it
      s_.table_->move_axes(positions_deg, max_rate_dps, accel_dps2);
      s_.last_target_ = positions_deg;
      s_.status_.reset();
    });
  }
  void set_rate(turntable::Axis axis, double rate_dps, double accel_dps2) override {
    locked([&] {
      s_.last_target_.reset();
      s_.table_->set_rate(axis, rate_dps, accel_dps2);
    });
  }
  void clear_fault() override {
    locked([&] { s_.table_->clear_fault(); });
  }
  turntable::TurntableStatus status() override {
    return locked([&] {
      const double now = steady_s();
      if (!s_.status_ || now - s_.status_time_s_ > kStatusMaxAgeS) {
        s_.status_ = s_.table_->status();
        s_.status_time_s_ = now;
      }
      return *s_.status_;
    });
  }
  turntable::InPositionRule done_rule(const turntable::InPositionRule& requested) const override {
    return s_.table_->done_rule(requested);
  }
  std::optional<turntable::StationLimits> controller_limits() override {
    return locked([&] { return s_.table_->controller_limits(); });
  }

 private:
  // This run's end: the table stops when no run holds it any more, or at once when it failed.
  void let_go() noexcept {
    const std::lock_guard<std::mutex> lock(s_.mutex_);
    s_.holding_[run_] = false;
    const bool faulted = s_.status_ && (s_.status_->fault || s_.status_->emergency_stop);
    if (faulted && s_.failure_.empty())
      s_.failure_ =
          "it reports " + (s_.status_->emergency_stop ? std::string("an emergency stop")
                                                      : "fault " + s_.status_->fault_name);
    const bool last = std::ranges::none_of(s_.holding_, [](bool h) { return h; });
    if (s_.stopped_ || !(last || faulted || !s_.failure_.empty())) return;
    s_.stopped_ = true;
    s_.table_->stop_all();
    s_.table_->disable();
    spdlog::info("turntable: stopped and disabled ({})",
                 last ? "every run of the batch has ended" : "the table failed");
  }

  SharedTurntable& s_;
  std::size_t run_;
};

SharedTurntable::SharedTurntable(std::unique_ptr<turntable::Turntable> table, int runs)
    : table_(std::move(table)), holding_(static_cast<std::size_t>(std::max(runs, 1)), true) {}

SharedTurntable::~SharedTurntable() {
  // Nothing is left moving, whatever happened to the runs.
  if (!stopped_ && table_) {
    table_->stop_all();
    table_->disable();
  }
}

std::unique_ptr<turntable::Turntable> SharedTurntable::for_run(int run) {
  return std::make_unique<Handle>(*this, run);
}

}  // namespace hilt::run
