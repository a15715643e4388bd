#pragma once
// The runs of a batch (several units on one table, one run each; docs/batch.md) meet here before
// each table step: the table moves when every run still going has reached the step, so no unit's
// own step (its scheme, its estimate) is cut short by a move. A run that ended, however it ended,
// leaves and holds nobody back. Thread-safe: each run's engine calls it from its own thread.
#include <mutex>
#include <optional>
#include <vector>

namespace hilt::procedures {

class TableBarrier {
 public:
  explicit TableBarrier(int runs);

  // Run `run` (0 .. runs-1) has reached step `step` at `now_s` of its clock.
  void arrive(int run, int step, double now_s);
  // Once every run still in the batch has reached `step` (or a later one): the latest clock time
  // at which one arrived (a simulated rig lets its virtual time catch up to it); none before.
  std::optional<double> released(int step) const;
  // Run `run` has ended.
  void leave(int run);

 private:
  mutable std::mutex mutex_;
  std::vector<int> reached_;  // the last step each run arrived at, -1: none yet
  std::vector<bool> gone_;
  std::vector<double> arrived_s_;  // when each run arrived at reached_
};

}  // namespace hilt::procedures
