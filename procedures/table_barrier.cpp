#include "procedures/table_barrier.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace hilt::procedures {

TableBarrier::TableBarrier(int runs)
    : reached_(static_cast<std::size_t>(std::max(runs, 0)), -1),
      gone_(reached_.size(), false),
      arrived_s_(reached_.size(), 0.0) {
  if (runs < 1) throw Error("a batch has at least one run");
}

void TableBarrier::arrive(int run, int step, double now_s) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const auto i = static_cast<std::size_t>(run);
  reached_.at(i) = step;
  arrived_s_.at(i) = now_s;
}

std::optional<double> TableBarrier::released(int step) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  double latest = -1e300;
  for (std::size_t i = 0; i < reached_.size(); ++i) {
    if (gone_[i]) continue;
    if (reached_[i] < step) return std::nullopt;
    if (reached_[i] == step) latest = std::max(latest, arrived_s_[i]);
  }
  return latest;
}

void TableBarrier::leave(int run) {
  const std::lock_guard<std::mutex> lock(mutex_);
  gone_.at(static_cast<std::size_t>(run)) = true;
}

}  // namespace hilt::procedures
