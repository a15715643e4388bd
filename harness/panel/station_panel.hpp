#pragma once
// The station behind the panel, without HTTP: starts runs on the one run engine (run::run_job, on
// a thread of its own, the same call `hilt run` makes), hands it the operator's prompt answers and
// abort, and reads the results database for the page (history, records). One run at a time;
// closing the browser does not stop it. Used from the server's thread.
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "db/fleet/fleet_target.hpp"
#include "db/results_store.hpp"
#include "harness/panel/live_run.hpp"
#include "harness/run/run_job.hpp"
#include "harness/station/station.hpp"

namespace hilt::panel {

struct PanelSetup {
  station::Station station;
  std::optional<std::filesystem::path> station_file;  // none: the built-in simulated rig
  std::filesystem::path db_path;
  sim::SimOptions sim;                       // the simulated rig's unit
  std::vector<sim::SimOptions> sim_sockets;  // one per socket, when they differ
  double sim_time_scale = 0.0;  // > 0: its virtual time paced at this many times real time
  run::ReportWriter report_writer;
  const std::atomic<int>* stop_signal = nullptr;  // the server's SIGINT/SIGTERM
  // The fleet server runs upload to, as the face resolved it (hilt serve: $HILT_FLEET_URL, else
  // the station file's); none: no upload.
  std::optional<fleet::FleetTarget> fleet;
};

// A form field that is refused, with the message the operator sees at the field.
class FieldError : public InputError {
 public:
  FieldError(std::string field, const std::string& message)
      : InputError(field + ": " + message), field_(std::move(field)), message_(message) {}
  const std::string& field() const noexcept { return field_; }
  const std::string& message() const noexcept { return message_; }

 private:
  std::string field_;
  std::string message_;
};

// A request that does not fit the station's state (a start while a run is on): HTTP 409.
class Conflict : public Error {
 public:
  using Error::Error;
};

struct StartForm {
  std::string serial;
  std::string operator_name;
  std::string procedure;
};

// Serial numbers: 1..64 of letters, digits and - _ . / : # + (what barcode labels carry);
// surrounding blanks, which a scanner may add, are trimmed. Operator names: 1..64 characters, no
// control characters. Throws FieldError.
std::string check_serial(std::string_view text);
std::string check_operator(std::string_view text);

class StationPanel {
 public:
  // `changed` is called on any thread whenever what the page shows changed (urgent: push now).
  StationPanel(PanelSetup setup, std::function<void(bool urgent)> changed);
  // Asks a running run to abort (the table is safe-stopped) and waits for it.
  ~StationPanel();
  StationPanel(const StationPanel&) = delete;
  StationPanel& operator=(const StationPanel&) = delete;

  const station::Station& station() const noexcept { return setup_.station; }
  const std::optional<fleet::FleetTarget>& fleet() const noexcept { return setup_.fleet; }
  db::ResultsStore& store() noexcept { return store_; }

  // Validates the form (FieldError) and starts the run (Conflict while one is on).
  void start(const StartForm& form, const run::Actor& by);
  // Conflict when no run is on.
  void abort(const run::Actor& by);
  // Conflict when `prompt_id` is not the pending prompt.
  void answer(std::int64_t prompt_id, procedures::PromptAnswer answer, const run::Actor& by);

  bool running() const;
  // The phase of the newest run started here ("starting", "running", "finished", "failed"), or
  // "none".
  std::string phase() const;
  db::RunId run_id() const;
  // What the page shows of the current or latest run: the live run while it is on, then its
  // record; after a restart the station's newest recorded run (an interrupted one among them).
  nlohmann::json run_view();
  // Wall time (ms) of the engine event behind the last change.
  std::int64_t event_ms() const;
  // The oldest change since the last call (LiveRun::take_event_ms).
  std::int64_t take_event_ms();

  // Waits for the engine's thread (after an abort, or at the end of the run).
  void join();
  // Aborts a run that is on (safe stop, recorded) and waits for it.
  void stop();

 private:
  PanelSetup setup_;
  std::function<void(bool)> changed_;
  db::ResultsStore store_;
  std::shared_ptr<LiveRun> live_;
  std::thread thread_;
  std::atomic<bool> thread_done_{true};
  // The record of a finished run, read once.
  db::RunId cached_run_ = 0;
  nlohmann::json cached_view_;
};

}  // namespace hilt::panel
