#pragma once
// One real turntable under a batch's runs (several units on one table, one run each;
// docs/batch.md). Each run drives its own handle (for_run), every handle the same table:
//  - connect, identify and enable happen once, for all;
//  - a move that every run asks for (the same target after the table barrier,
//    procedures/table_barrier.hpp) is commanded once: the first asks, the others find it asked;
//  - status is read once for all every kStatusMaxAgeS;
//  - stop_all and disable from one run's end release that run's hold: the table stops and is
//    disabled when the last run lets go, or at once when the table itself failed (a call threw, or
//    it reports a fault), which every other run then hears as its own abort.
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "turntable/turntable.hpp"

namespace hilt::run {

class SharedTurntable {
 public:
  static constexpr double kStatusMaxAgeS = 0.1;

  SharedTurntable(std::unique_ptr<turntable::Turntable> table, int runs);
  ~SharedTurntable();
  // Run `run`'s handle (0 .. runs-1); it must not outlive this.
  std::unique_ptr<turntable::Turntable> for_run(int run);

  class Handle;

 private:
  friend class Handle;
  std::mutex mutex_;
  std::unique_ptr<turntable::Turntable> table_;
  std::vector<bool> holding_;  // the runs that have not let go of the table yet
  bool connected_ = false, enabled_ = false, stopped_ = false;
  std::optional<turntable::Identity> identity_;
  std::optional<std::array<double, turntable::kAxisCount>> last_target_;
  std::optional<turntable::TurntableStatus> status_;
  double status_time_s_ = -1e300;
  std::string failure_;  // the table's own failure, once it failed: every run aborts with it
};

}  // namespace hilt::run
