#include "harness/panel/station_panel.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>

#include "harness/panel/run_view.hpp"

namespace hilt::panel {

namespace {

constexpr std::size_t kMaxFieldChars = 64;

std::string_view trim(std::string_view s) {
  while (!s.empty() &&
         (s.front() == ' ' || s.front() == '\t' || s.front() == '\r' || s.front() == '\n'))
    s.remove_prefix(1);
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '\n'))
    s.remove_suffix(1);
  return s;
}

// Code points in valid UTF-8 (nullopt when it is not).
std::optional<std::size_t> utf8_length(std::string_view s) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.size(); ++n) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t len = c < 0x80         ? 1
                            : (c >> 5) == 6  ? 2
                            : (c >> 4) == 14 ? 3
                            : (c >> 3) == 30 ? 4
                                             : 0;
    if (len == 0 || i + len > s.size()) return std::nullopt;
    for (std::size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return std::nullopt;
    i += len;
  }
  return n;
}

}  // namespace

std::string check_serial(std::string_view text) {
  const std::string_view s = trim(text);
  if (s.empty()) throw FieldError("serial", "scan or type the unit's serial number");
  if (s.size() > kMaxFieldChars)
    throw FieldError("serial", "at most " + std::to_string(kMaxFieldChars) + " characters (got " +
                                   std::to_string(s.size()) + ")");
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) &&
        std::string_view("-_./:#+").find(c) == std::string_view::npos)
      throw FieldError("serial",
                       "only letters, digits and - _ . / : # + (is the scanner's layout right?)");
  return std::string(s);
}

std::string check_operator(std::string_view text) {
  const std::string_view s = trim(text);
  if (s.empty()) throw FieldError("operator", "enter your name");
  const std::optional<std::size_t> chars = utf8_length(s);
  if (!chars) throw FieldError("operator", "not valid UTF-8 text");
  if (*chars > kMaxFieldChars)
    throw FieldError("operator", "at most " + std::to_string(kMaxFieldChars) + " characters");
  for (char c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      throw FieldError("operator", "no control characters");
  return std::string(s);
}

StationPanel::StationPanel(PanelSetup setup, std::function<void(bool urgent)> changed)
    : setup_(std::move(setup)),
      changed_(std::move(changed)),
      // Opening marks the runs of dead writers interrupted, as `hilt run` does.
      store_(db::ResultsStore::open(setup_.db_path)) {
  for (db::RunId id : store_.open_report().interrupted_runs)
    std::cerr << "hilt serve: run " << id
              << " was left running by a process that is gone: marked interrupted\n";
}

StationPanel::~StationPanel() { stop(); }

void StationPanel::stop() {
  if (live_ && !thread_done_) live_->request_abort({"hilt serve", "shutdown"});
  join();
}

void StationPanel::join() {
  if (thread_.joinable()) thread_.join();
}

bool StationPanel::running() const { return !thread_done_; }

void StationPanel::start(const StartForm& form, const run::Actor& by) {
  const std::string serial = check_serial(form.serial);
  const std::string operator_name = check_operator(form.operator_name);
  const std::vector<std::string>& allowed = setup_.station.procedures.allowed;
  if (std::find(allowed.begin(), allowed.end(), form.procedure) == allowed.end())
    throw FieldError("procedure", "not one of this station's procedures");
  if (running()) throw Conflict("a run is on: abort it or wait for its verdict");
  join();  // the previous run's thread has ended

  run::RunRequest request;
  request.procedure = form.procedure;
  request.station_file = setup_.station_file;
  request.unit_serial = serial;
  request.operator_name = operator_name;
  request.db_path = setup_.db_path;
  request.fleet = setup_.fleet;
  request.sim = setup_.sim;
  request.sim_sockets = setup_.sim_sockets;
  request.sim_time_scale = setup_.sim_time_scale;
  request.report_writer = setup_.report_writer;
  request.client = by.client;
  request.stop_signal = setup_.stop_signal;
  live_ = std::make_shared<LiveRun>(serial, operator_name, form.procedure, changed_);
  cached_run_ = 0;
  thread_done_ = false;
  thread_ = std::thread([this, request, live = live_] {
    try {
      run::run_job(request, *live);
    } catch (const std::exception& e) {
      std::cerr << "hilt serve: the run could not start: " << e.what() << '\n';
      live->start_failed(e.what());
    }
    thread_done_ = true;
    if (changed_) changed_(true);
  });
  if (changed_) changed_(true);
}

void StationPanel::abort(const run::Actor& by) {
  if (!live_ || !running()) throw Conflict("no run is on");
  live_->request_abort(by);
}

void StationPanel::answer(std::int64_t prompt_id, procedures::PromptAnswer answer,
                          const run::Actor& by) {
  if (!live_ || !live_->answer_prompt(prompt_id, answer, by))
    throw Conflict("that prompt is no longer open");
}

std::string StationPanel::phase() const { return live_ ? live_->phase() : "none"; }
db::RunId StationPanel::run_id() const { return live_ ? live_->run_id() : 0; }
std::int64_t StationPanel::event_ms() const { return live_ ? live_->event_ms() : 0; }
std::int64_t StationPanel::take_event_ms() { return live_ ? live_->take_event_ms() : 0; }

nlohmann::json StationPanel::run_view() {
  db::RunId id = 0;
  if (live_) {
    // Live until the engine's thread has recorded the end and left; then the record.
    if (running() || live_->phase() == "failed" || live_->run_id() == 0) return live_->view();
    id = live_->run_id();
  } else {
    db::HistoryFilter latest;
    latest.station_name = setup_.station.id;
    latest.limit = 1;
    const std::vector<db::RunSummary> runs = store_.history(latest);
    if (runs.empty()) return nullptr;
    id = runs.front().id;
  }
  if (id != cached_run_) {
    cached_view_ = panel::run_view(store_.run(id));
    // A run left `running` by another process (a `hilt run` beside the panel) is shown as
    // recorded; its live view is that process's.
    cached_run_ = cached_view_["phase"] == "finished" ? id : 0;
  }
  return cached_view_;
}

}  // namespace hilt::panel
