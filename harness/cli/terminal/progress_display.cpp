#include "harness/cli/terminal/progress_display.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "harness/cli/terminal/run_output.hpp"

namespace hilt::terminal {

std::string format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  const long h = total / 3600, m = (total / 60) % 60, s = total % 60;
  char buf[32];
  if (h > 0)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", h, m, s);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", m, s);
  return buf;
}

std::string progress_line(const procedures::ProgressUpdate& u, int bar_width) {
  std::string line = "[" + std::to_string(u.step_index + 1) + "/" + std::to_string(u.step_count) +
                     "] " + u.step_name + "  " + format_duration(u.done_s);
  if (u.expected_s > 0) {
    const double fraction = std::clamp(u.done_s / u.expected_s, 0.0, 1.0);
    const int filled = static_cast<int>(std::lround(fraction * bar_width));
    line += " / " + format_duration(u.expected_s) + "  [" + std::string(filled, '#') +
            std::string(bar_width - filled, '-') + "] " +
            std::to_string(static_cast<int>(std::floor(fraction * 100))) + "%";
  }
  line += "  frames " + std::to_string(u.frames) + "  crc " + std::to_string(u.crc_errors);
  return line;
}

ProgressDisplay::ProgressDisplay(std::FILE* out, std::ostream& verdict, bool terminal,
                                 bool interactive, double log_interval_s, std::string label)
    : out_(out),
      verdict_(verdict),
      terminal_(terminal),
      interactive_(interactive),
      log_interval_s_(log_interval_s),
      label_(std::move(label)) {}

run::PromptReply ProgressDisplay::prompt(const std::string& message) {
  if (!interactive_) {
    run::PromptReply refused;
    refused.cannot_ask = "the operator prompt \"" + message +
                         "\" cannot be asked (stdin is not a terminal) on a hardware station: "
                         "answer it at a terminal, or give --yes to skip prompts";
    return refused;
  }
  clear_line();
  std::fprintf(out_, "\n%s: %s\n  [Enter] continue, [a] abort: ", label_.c_str(), message.c_str());
  std::fflush(out_);
  run::PromptReply reply{procedures::PromptAnswer::kAbort, {operator_name_, "terminal"}, {}};
  std::string line;
  if (!std::getline(std::cin, line)) return reply;  // stdin closed: nobody to continue
  if (line != "a" && line != "A" && line != "abort")
    reply.answer = procedures::PromptAnswer::kContinue;
  return reply;
}

void ProgressDisplay::clear_line() {
  if (line_open_) {
    std::fputs("\r\033[K", out_);
    line_open_ = false;
  }
}

void ProgressDisplay::draw(const procedures::ProgressUpdate& u) {
  if (terminal_) {
    std::fprintf(out_, "\r\033[K%s", progress_line(u, 24).c_str());
    line_open_ = true;
  } else {
    std::fprintf(out_, "%s: %s\n", label_.c_str(), progress_line(u, 20).c_str());
  }
  std::fflush(out_);
}

void ProgressDisplay::step_started(const procedures::ProgressUpdate& u) {
  clear_line();
  if (!terminal_) {
    std::fprintf(out_, "%s: step %d/%d: %s\n", label_.c_str(), u.step_index + 1, u.step_count,
                 u.step_name.c_str());
    std::fflush(out_);
  }
  last_draw_ = std::chrono::steady_clock::now();
  if (terminal_) draw(u);
}

void ProgressDisplay::update(const procedures::ProgressUpdate& u) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (since < (terminal_ ? 0.1 : log_interval_s_)) return;
  last_draw_ = now;
  draw(u);
}

void ProgressDisplay::step_finished(const procedures::ProgressUpdate& u, StepStatus status,
                                    const std::string& message) {
  clear_line();
  std::fprintf(out_, "%s: step %d/%d: %s: %s (%s rig time)%s%s\n", label_.c_str(), u.step_index + 1,
               u.step_count, u.step_name.c_str(), std::string(to_string(status)).c_str(),
               format_duration(u.done_s).c_str(), message.empty() ? "" : ": ", message.c_str());
  std::fflush(out_);
}

void ProgressDisplay::run_finished(const run::RunOutcome& outcome) {
  clear_line();
  std::fflush(out_);
  print_run_outcome(outcome, verdict_);
  verdict_.flush();
}

void ProgressDisplay::message(const std::string& text) {
  clear_line();
  std::fprintf(out_, "%s: %s\n", label_.c_str(), text.c_str());
  std::fflush(out_);
}

}  // namespace hilt::terminal
