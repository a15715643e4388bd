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

std::string serial_field(const station::Station& station, std::size_t socket) {
  return socket == 0 ? "serial" : "serial-" + station.sockets.at(socket).name;
}

std::vector<std::string> check_serials(const StartForm& form, const station::Station& station) {
  const std::size_t n = station.sockets.size();
  std::vector<std::string> given = form.serials;
  if (given.empty()) {
    given.assign(n, "");
    given[0] = form.serial;
  } else if (!form.serial.empty()) {
    throw FieldError("serials", "give serial (socket " + station.sockets[0].name +
                                    ") or serials (every socket), not both");
  }
  if (given.size() != n) {
    std::string names;
    for (const station::Socket& s : station.sockets) names += (names.empty() ? "" : ", ") + s.name;
    throw FieldError("serials", "this station has " + std::to_string(n) + " sockets (" + names +
                                    "): one serial number per socket, empty or \"-\" for an " +
                                    "empty socket (got " + std::to_string(given.size()) + ")");
  }
  std::vector<std::string> serials;
  for (std::size_t k = 0; k < n; ++k) {
    const std::string_view text = trim(given[k]);
    if (text.empty() || text == "-") {
      serials.push_back("-");
      continue;
    }
    const std::string field = serial_field(station, k);
    const std::string socket = "socket " + station.sockets[k].name + ": ";
    try {
      serials.push_back(check_serial(text));
    } catch (const FieldError& e) {
      throw FieldError(field, n == 1 ? e.message() : socket + e.message());
    }
    for (std::size_t j = 0; j < k; ++j)
      if (serials[j] == serials[k])
        throw FieldError(field, socket + serials[k] + " is in socket " + station.sockets[j].name +
                                    " too (one unit, one socket)");
  }
  if (std::all_of(serials.begin(), serials.end(), [](const std::string& s) { return s == "-"; })) {
    if (n == 1) check_serial("");  // the message of a station of one socket
    throw FieldError("serial",
                     "scan or type at least one unit's serial number (an empty field leaves its "
                     "socket empty)");
  }
  return serials;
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
  if (!thread_done_)
    for (const std::shared_ptr<LiveRun>& live : lives_)
      if (live) live->request_abort({"hilt serve", "shutdown"});
  join();
}

void StationPanel::join() {
  if (thread_.joinable()) thread_.join();
}

bool StationPanel::running() const { return !thread_done_; }

void StationPanel::start(const StartForm& form, const run::Actor& by) {
  const std::vector<std::string> serials = check_serials(form, setup_.station);
  const std::string operator_name = check_operator(form.operator_name);
  const std::vector<std::string>& allowed = setup_.station.procedures.allowed;
  if (std::find(allowed.begin(), allowed.end(), form.procedure) == allowed.end())
    throw FieldError("procedure", "not one of this station's procedures");
  if (running()) throw Conflict("a run is on: abort it or wait for its verdict");
  join();  // the previous run's thread has ended

  run::RunRequest request;
  request.procedure = form.procedure;
  request.station_file = setup_.station_file;
  // A station of one socket runs exactly as `hilt run --unit SN` does.
  if (serials.size() == 1)
    request.unit_serial = serials.front();
  else
    request.unit_serials = serials;
  request.sim_units = setup_.sim_units;
  request.operator_name = operator_name;
  request.db_path = setup_.db_path;
  request.fleet = setup_.fleet;
  request.sim = setup_.sim;
  request.sim_sockets = setup_.sim_sockets;
  request.sim_time_scale = setup_.sim_time_scale;
  request.report_writer = setup_.report_writer;
  request.client = by.client;
  request.stop_signal = setup_.stop_signal;
  lives_.assign(serials.size(), nullptr);
  first_.reset();
  std::vector<std::string> names;
  for (std::size_t k = 0; k < serials.size(); ++k) {
    names.push_back(setup_.station.sockets[k].name);
    if (serials[k] == "-") continue;
    lives_[k] = std::make_shared<LiveRun>(serials[k], operator_name, form.procedure, changed_);
    if (!first_) first_ = lives_[k];
  }
  finished_views_.clear();
  thread_done_ = false;
  thread_ = std::thread([this, request, lives = lives_, names, first = first_] {
    // Each socket's run reports to its socket's LiveRun, from that run's thread.
    const run::SocketEvents events = [&](const run::SocketFace& face) -> run::RunEvents& {
      for (std::size_t k = 0; k < names.size(); ++k)
        if (names[k] == face.socket && lives[k]) return *lives[k];
      return *first;  // a station of one socket, whatever its socket's name
    };
    try {
      run::run_batch(request, events);
    } catch (const std::exception& e) {
      std::cerr << "hilt serve: the run could not start: " << e.what() << '\n';
      for (const std::shared_ptr<LiveRun>& live : lives)
        if (live) live->start_failed(e.what());
    }
    thread_done_ = true;
    if (changed_) changed_(true);
  });
  if (changed_) changed_(true);
}

void StationPanel::abort(const run::Actor& by) {
  if (!first_ || !running()) throw Conflict("no run is on");
  // An abort ends the whole batch: every run polls its own face.
  for (const std::shared_ptr<LiveRun>& live : lives_)
    if (live) live->request_abort(by);
}

void StationPanel::answer(std::int64_t prompt_id, procedures::PromptAnswer answer,
                          const run::Actor& by) {
  // A batch asks a prompt once, on one socket's face (run::PromptsOnce): whichever has it open.
  for (const std::shared_ptr<LiveRun>& live : lives_)
    if (live && live->answer_prompt(prompt_id, answer, by)) return;
  throw Conflict("that prompt is no longer open");
}

std::string StationPanel::phase() const { return first_ ? first_->phase() : "none"; }
db::RunId StationPanel::run_id() const { return first_ ? first_->run_id() : 0; }

std::int64_t StationPanel::event_ms() const {
  std::int64_t newest = 0;
  for (const std::shared_ptr<LiveRun>& live : lives_)
    if (live) newest = std::max(newest, live->event_ms());
  return newest;
}

std::int64_t StationPanel::take_event_ms() {
  std::int64_t oldest = 0;
  for (const std::shared_ptr<LiveRun>& live : lives_) {
    const std::int64_t ms = live ? live->take_event_ms() : 0;
    if (ms != 0 && (oldest == 0 || ms < oldest)) oldest = ms;
  }
  return oldest;
}

nlohmann::json StationPanel::record_view(db::RunId id) {
  if (auto it = finished_views_.find(id); it != finished_views_.end()) return it->second;
  nlohmann::json view = panel::run_view(store_.run(id));
  // A run left `running` by another process (a `hilt run` beside the panel) is shown as
  // recorded, read again each time; its live view is that process's.
  if (view["phase"] == "finished") {
    if (finished_views_.size() >= 64) finished_views_.clear();
    finished_views_[id] = view;
  }
  return view;
}

nlohmann::json StationPanel::socket_run(const LiveRun& live) {
  // Live until the run is recorded (its socket's run_finished); the others may still be going.
  const db::RunId id = live.run_id();
  if (id == 0 || live.phase() != "finished") return live.view();
  return record_view(id);
}

StationPanel::Views StationPanel::views() {
  const std::vector<station::Socket>& sockets = setup_.station.sockets;
  std::vector<nlohmann::json> runs(sockets.size(), nullptr);
  if (!lives_.empty()) {
    for (std::size_t k = 0; k < sockets.size() && k < lives_.size(); ++k)
      if (lives_[k]) runs[k] = socket_run(*lives_[k]);
  } else {
    // Nothing started here yet: the station's newest run, and the rest of its batch.
    db::HistoryFilter latest;
    latest.station_name = setup_.station.id;
    latest.limit = 1;
    const std::vector<db::RunSummary> newest = store_.history(latest);
    if (!newest.empty()) {
      const nlohmann::json view = record_view(newest.front().id);
      std::size_t placed = 0;
      for (const nlohmann::json& member : view["batch"])
        for (std::size_t k = 0; k < sockets.size(); ++k)
          if (member["socket"] == sockets[k].name) {
            runs[k] = record_view(member["id"].get<db::RunId>());
            ++placed;
          }
      if (placed == 0) runs[0] = view;  // a run on its own (or of another fixture)
    }
  }
  Views v{nullptr, nlohmann::json::array()};
  for (std::size_t k = 0; k < sockets.size(); ++k) {
    if (v.run.is_null() && !runs[k].is_null()) v.run = runs[k];
    v.sockets.push_back({{"socket", sockets[k].name}, {"run", std::move(runs[k])}});
  }
  return v;
}

}  // namespace hilt::panel
