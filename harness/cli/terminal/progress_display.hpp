#pragma once
// The terminal face of a run (`hilt run`'s RunEvents). Progress and log lines on stderr: on a
// terminal one live line per step (step, rig time done and expected, frames, CRC errors, a bar),
// redrawn at most 10 times a second of wall time; otherwise plain log lines (one per step start and
// end, and one every `log_interval_s` of wall time). When interactive, the procedure's prompts are
// asked on stdin; otherwise a prompt that reaches it is refused, naming --yes. The finished run's
// verdict table goes to `verdict` (stdout).
#include <chrono>
#include <cstdio>
#include <ostream>
#include <string>

#include "harness/run/run_events.hpp"

namespace hilt::terminal {

class ProgressDisplay final : public run::RunEvents {
 public:
  // terminal: draw the live line; otherwise log lines. interactive: ask prompts on stdin. Every
  // line starts with `label` ("hilt run", or "hilt run [B BA-2]" for a batch's socket).
  ProgressDisplay(std::FILE* out, std::ostream& verdict, bool terminal, bool interactive = false,
                  double log_interval_s = 10.0, std::string label = "hilt run");

  void run_started(const run::RunStarted& run) override { operator_name_ = run.operator_name; }
  bool interactive() const override { return interactive_; }
  run::PromptReply prompt(const std::string& message) override;
  void step_started(const procedures::ProgressUpdate& u) override;
  void update(const procedures::ProgressUpdate& u) override;
  void step_finished(const procedures::ProgressUpdate& u, StepStatus status,
                     const std::string& message) override;
  void message(const std::string& text) override;
  void log(const std::string& line) override { message(line); }
  void run_finished(const run::RunOutcome& outcome) override;

 private:
  void draw(const procedures::ProgressUpdate& u);
  void clear_line();

  std::FILE* out_;
  std::ostream& verdict_;
  bool terminal_;
  bool interactive_;
  double log_interval_s_;
  std::string label_;
  std::string operator_name_;
  std::chrono::steady_clock::time_point last_draw_{};
  bool line_open_ = false;
};

// "1:02:03" / "12:34" for a duration in seconds.
std::string format_duration(double seconds);
// The live line of a step, e.g.
// "[3/7] rotation scheme at 1, 6 and 12 deg/s  1:02:03 / 2:00:40  [######------]  51%  frames
// 744600  crc 0"
std::string progress_line(const procedures::ProgressUpdate& u, int bar_width);

}  // namespace hilt::terminal
