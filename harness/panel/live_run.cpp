#include "harness/panel/live_run.hpp"

#include <cmath>
#include <iostream>
#include <utility>

#include "core/angles.hpp"

namespace hilt::panel {

namespace {

using nlohmann::json;

// The live plot: the unit's heading over the last kPlotWindowS of the step's rig time, one point
// every kPlotStepS (the stairs at the turn-rounds are seconds wide).
constexpr double kPlotStepS = 0.5;
constexpr double kPlotWindowS = 90.0;
constexpr std::size_t kLogLines = 20;

std::int64_t wall_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// NaN and infinities are not JSON: null.
json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

LiveRun::LiveRun(std::string unit, std::string operator_name, std::string procedure,
                 std::function<void(bool urgent)> changed)
    : changed_(std::move(changed)),
      unit_(std::move(unit)),
      operator_(std::move(operator_name)),
      procedure_(std::move(procedure)) {}

void LiveRun::touch(bool urgent, std::unique_lock<std::mutex>& lock) {
  event_ms_ = wall_ms();
  if (oldest_unsent_ms_ == 0) oldest_unsent_ms_ = event_ms_;
  lock.unlock();
  if (changed_) changed_(urgent);
}

void LiveRun::run_started(const run::RunStarted& run) {
  std::unique_lock lock(mutex_);
  run_ = run.run;
  phase_ = "running";
  procedure_ = run.procedure;
  version_ = run.procedure_version;
  station_ = run.station;
  unit_ = run.unit_serial;
  operator_ = run.operator_name;
  steps_.clear();
  for (const std::string& name : run.steps) steps_.push_back({name, "pending", ""});
  touch(true, lock);
}

void LiveRun::record(const procedures::ProgressUpdate& u) {
  if (u.nav) {
    if (plot_.empty() || u.done_s - plot_.back().first >= kPlotStepS)
      plot_.emplace_back(u.done_s, wrap_180(u.nav->heading_deg));
    while (!plot_.empty() && plot_.front().first < u.done_s - kPlotWindowS) plot_.pop_front();
  }
  current_ = u;
}

void LiveRun::step_started(const procedures::ProgressUpdate& u) {
  std::unique_lock lock(mutex_);
  plot_.clear();
  if (u.step_index >= 0 && static_cast<std::size_t>(u.step_index) < steps_.size())
    steps_[static_cast<std::size_t>(u.step_index)].status = "running";
  record(u);
  touch(true, lock);
}

void LiveRun::update(const procedures::ProgressUpdate& u) {
  std::unique_lock lock(mutex_);
  record(u);
  touch(false, lock);
}

void LiveRun::step_finished(const procedures::ProgressUpdate& u, hilt::StepStatus status,
                            const std::string& message) {
  std::unique_lock lock(mutex_);
  if (u.step_index >= 0 && static_cast<std::size_t>(u.step_index) < steps_.size()) {
    Step& step = steps_[static_cast<std::size_t>(u.step_index)];
    step.status = std::string(hilt::to_string(status));
    step.message = message;
  }
  record(u);
  touch(true, lock);
}

void LiveRun::message(const std::string& text) {
  std::unique_lock lock(mutex_);
  log_.push_back(text);
  if (log_.size() > kLogLines) log_.pop_front();
  touch(false, lock);
}

run::PromptReply LiveRun::prompt(const std::string& message) {
  std::unique_lock lock(mutex_);
  const std::int64_t id = ++prompts_asked_;
  prompt_id_ = id;
  prompt_message_ = message;
  prompt_reply_.reset();
  touch(true, lock);
  lock.lock();
  prompt_cv_.wait(lock, [&] { return prompt_reply_.has_value() || abort_.has_value(); });
  run::PromptReply reply = prompt_reply_
                               ? *prompt_reply_
                               : run::PromptReply{procedures::PromptAnswer::kAbort, *abort_, {}};
  prompt_id_ = 0;
  prompt_message_.clear();
  touch(true, lock);
  return reply;
}

std::optional<run::Actor> LiveRun::abort_requested() {
  std::lock_guard lock(mutex_);
  return abort_;
}

void LiveRun::run_finished(const run::RunOutcome& outcome) {
  log("run " + std::to_string(outcome.run) + " of unit " + outcome.unit_serial + ": " +
      std::string(to_string(outcome.result.status)) +
      (outcome.result.reason.empty() ? "" : ": " + outcome.result.reason));
  std::unique_lock lock(mutex_);
  run_ = outcome.run;
  phase_ = "finished";
  touch(true, lock);
}

void LiveRun::log(const std::string& line) { std::cerr << "hilt serve: " << line << std::endl; }

void LiveRun::start_failed(const std::string& error) {
  std::unique_lock lock(mutex_);
  if (phase_ != "starting") {
    // The run was recorded but the engine's thread ended with an exception after it: the record
    // says what happened; keep the message for the panel.
    phase_ = "finished";
    start_error_ = error;
  } else {
    phase_ = "failed";
    start_error_ = error;
  }
  touch(true, lock);
}

void LiveRun::request_abort(const run::Actor& by) {
  std::unique_lock lock(mutex_);
  if (!abort_) abort_ = by;
  prompt_cv_.notify_all();
  touch(true, lock);
}

bool LiveRun::answer_prompt(std::int64_t prompt_id, procedures::PromptAnswer answer,
                            const run::Actor& by) {
  std::unique_lock lock(mutex_);
  if (prompt_id == 0 || prompt_id != prompt_id_ || prompt_reply_) return false;
  prompt_reply_ = run::PromptReply{answer, by, {}};
  prompt_cv_.notify_all();
  return true;
}

std::string LiveRun::phase() const {
  std::lock_guard lock(mutex_);
  return phase_;
}

db::RunId LiveRun::run_id() const {
  std::lock_guard lock(mutex_);
  return run_;
}

std::string LiveRun::start_error() const {
  std::lock_guard lock(mutex_);
  return start_error_;
}

std::int64_t LiveRun::event_ms() const {
  std::lock_guard lock(mutex_);
  return event_ms_;
}

std::int64_t LiveRun::take_event_ms() {
  std::lock_guard lock(mutex_);
  return std::exchange(oldest_unsent_ms_, 0);
}

json LiveRun::view() const {
  std::lock_guard lock(mutex_);
  json v = {{"id", run_ == 0 ? json(nullptr) : json(run_)},
            {"phase", phase_},
            {"status", phase_ == "failed" ? "error" : "running"},
            {"reason", start_error_},
            {"unit", unit_},
            {"operator", operator_},
            {"procedure", procedure_},
            {"procedure_version", version_},
            {"station", station_}};
  json steps = json::array();
  for (const Step& s : steps_)
    steps.push_back({{"name", s.name}, {"status", s.status}, {"message", s.message}});
  v["steps"] = std::move(steps);
  v["current"] = nullptr;
  v["table"] = nullptr;
  v["nav"] = nullptr;
  if (current_) {
    const procedures::ProgressUpdate& u = *current_;
    v["current"] = {{"index", u.step_index},
                    {"count", u.step_count},
                    {"name", u.step_name},
                    {"done_s", number(u.done_s)},
                    {"expected_s", number(u.expected_s)},
                    {"frames", u.frames},
                    {"crc_errors", u.crc_errors},
                    {"frame_loss_pct", number(u.frame_loss_pct)}};
    if (u.table) {
      json axes = json::array();
      const char* names[] = {"outer", "middle", "inner"};
      for (std::size_t k = 0; k < u.table->axes.size(); ++k)
        axes.push_back({{"axis", names[k]},
                        {"position_deg", number(u.table->axes[k].position_deg)},
                        {"rate_dps", number(u.table->axes[k].rate_dps)},
                        {"moving", u.table->axes[k].moving}});
      v["table"] = {{"axes", std::move(axes)},
                    {"enabled", u.table->remote_enabled},
                    {"moving", u.table->any_moving}};
    }
    if (u.nav)
      v["nav"] = {
          {"heading_deg", number(u.nav->heading_deg)}, {"pitch_deg", number(u.nav->pitch_deg)},
          {"roll_deg", number(u.nav->roll_deg)},       {"inner_deg", number(u.nav->inner_deg)},
          {"outer_deg", number(u.nav->outer_deg)},     {"scheme_step", u.nav->scheme_step()}};
  }
  json t = json::array(), heading = json::array();
  for (const auto& [time_s, heading_deg] : plot_) {
    t.push_back(time_s);
    heading.push_back(number(heading_deg));
  }
  v["plot"] = {{"t_s", std::move(t)}, {"heading_deg", std::move(heading)}};
  v["prompt"] =
      prompt_id_ == 0 ? json(nullptr) : json{{"id", prompt_id_}, {"message", prompt_message_}};
  v["abort"] = abort_ ? json{{"by", abort_->name}, {"client", abort_->client}} : json(nullptr);
  v["log"] = json(std::vector<std::string>(log_.begin(), log_.end()));
  return v;
}

}  // namespace hilt::panel
