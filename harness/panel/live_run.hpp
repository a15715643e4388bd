#pragma once
// The panel's face of one run (its run::RunEvents): what the engine reports, kept as the state the
// browsers are shown, and the operator's prompt answers and abort handed back to the engine. The
// engine calls it on its thread; the server reads snapshots and answers on its own. The run's
// verdict, once it is recorded, comes from the database (run_view.hpp), not from here.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "harness/run/run_job.hpp"

namespace hilt::panel {

class LiveRun final : public run::RunEvents {
 public:
  // `changed` is called after every change (on the engine's thread, under no lock); `urgent` for
  // the changes an operator waits for (a step starts or ends, a prompt, the end of the run).
  LiveRun(std::string unit, std::string operator_name, std::string procedure,
          std::function<void(bool urgent)> changed);

  // ---- run::RunEvents, on the engine's thread ----
  void run_started(const run::RunStarted& run) override;
  void step_started(const procedures::ProgressUpdate& u) override;
  void update(const procedures::ProgressUpdate& u) override;
  void step_finished(const procedures::ProgressUpdate& u, hilt::StepStatus status,
                     const std::string& message) override;
  void message(const std::string& text) override;
  bool interactive() const override { return true; }
  // Blocks until answer_prompt() or request_abort().
  run::PromptReply prompt(const std::string& message) override;
  std::optional<run::Actor> abort_requested() override;
  void run_finished(const run::RunOutcome& outcome) override;
  // The station's log: the server's stderr, as for `hilt run`.
  void log(const std::string& line) override;

  // The engine's thread ended without a recorded run (a rig that could not be opened, a bad file).
  void start_failed(const std::string& error);

  // ---- From the server ----
  // Asks the engine to abort (at its next poll; a pending prompt is answered abort by `by`).
  void request_abort(const run::Actor& by);
  // false when `prompt_id` is not the pending prompt (already answered, or never asked).
  bool answer_prompt(std::int64_t prompt_id, procedures::PromptAnswer answer, const run::Actor& by);

  // "starting" (no row yet), "running", "finished" (recorded), "failed" (never started).
  std::string phase() const;
  db::RunId run_id() const;
  std::string start_error() const;
  // The live view: { id, phase, unit, operator, procedure, steps [...], current, table, nav,
  // plot, prompt, abort, log } (docs/panel.md); event_ms: wall time of the engine event behind it.
  nlohmann::json view() const;
  std::int64_t event_ms() const;
  // The wall time of the oldest change since the last call (0: none): what a push carries.
  std::int64_t take_event_ms();

 private:
  struct Step {
    std::string name;
    std::string status = "pending";
    std::string message;
  };
  void touch(bool urgent, std::unique_lock<std::mutex>& lock);
  void record(const procedures::ProgressUpdate& u);

  std::function<void(bool)> changed_;
  mutable std::mutex mutex_;
  std::condition_variable prompt_cv_;
  std::string unit_, operator_, procedure_, version_, station_;
  std::string phase_ = "starting";
  std::string start_error_;
  db::RunId run_ = 0;
  std::vector<Step> steps_;
  std::optional<procedures::ProgressUpdate> current_;
  std::deque<std::pair<double, double>> plot_;  // rig time of the step (s), unit heading (deg)
  std::deque<std::string> log_;                 // the engine's messages, newest last
  std::int64_t prompt_id_ = 0;                  // of the pending prompt; 0: none
  std::string prompt_message_;
  std::optional<run::PromptReply> prompt_reply_;
  std::optional<run::Actor> abort_;
  std::int64_t event_ms_ = 0;
  std::int64_t oldest_unsent_ms_ = 0;
  std::int64_t prompts_asked_ = 0;
};

}  // namespace hilt::panel
