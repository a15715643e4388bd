#pragma once
// The station behind the panel, without HTTP: starts runs on the one run engine (run::run_job, on
// a thread of its own, the same call `hilt run` makes), hands it the operator's prompt answers and
// abort, and reads the results database for the page (history, records). One batch at a time: on
// a station of several sockets one run per occupied socket (run::run_batch, docs/batch.md), each
// with its own LiveRun; a station of one socket runs one run as `hilt run` does. Closing the
// browser does not stop it. Used from the server's thread.
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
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
  // The built-in simulated station with this many sockets (run::RunRequest::sim_units); `station`
  // then has them (run::request_station).
  int sim_units = 0;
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
  std::string serial;                // socket A's (the first socket's)
  std::vector<std::string> serials;  // one per socket, in socket order; empty: `serial` alone
  std::string operator_name;
  std::string procedure;
};

// The form field of a socket's serial number: "serial" for the first socket (as on a station of
// one socket), "serial-B" for socket B.
std::string serial_field(const station::Station& station, std::size_t socket);

// Serial numbers: 1..64 of letters, digits and - _ . / : # + (what barcode labels carry);
// surrounding blanks, which a scanner may add, are trimmed. Operator names: 1..64 characters, no
// control characters. Throws FieldError.
std::string check_serial(std::string_view text);
std::string check_operator(std::string_view text);
// The serial numbers of a start, one per socket of `station` ("-" for a socket left empty: an
// empty field or "-"): as many as the station has sockets, each a serial number (check_serial),
// none twice, at least one. Throws FieldError naming the socket's field.
std::vector<std::string> check_serials(const StartForm& form, const station::Station& station);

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

  // Validates the form (FieldError) and starts the run, or the batch of runs (Conflict while one
  // is on).
  void start(const StartForm& form, const run::Actor& by);
  // Every run of the batch aborts. Conflict when no run is on.
  void abort(const run::Actor& by);
  // Conflict when `prompt_id` is not the pending prompt.
  void answer(std::int64_t prompt_id, procedures::PromptAnswer answer, const run::Actor& by);

  bool running() const;
  // The phase of the newest run started here ("starting", "running", "finished", "failed"), or
  // "none"; of the first occupied socket's run in a batch.
  std::string phase() const;
  db::RunId run_id() const;
  // What the page shows of the current or latest runs, per socket: each socket's live run while
  // it is on, then its record (as soon as that run is recorded, while the others go on); after a
  // restart the station's newest recorded run and the other runs of its batch.
  struct Views {
    nlohmann::json run;      // the first occupied socket's (what a station of one socket shows)
    nlohmann::json sockets;  // [{socket, run}] one per socket of the station; run null: empty
  };
  Views views();
  nlohmann::json run_view() { return views().run; }
  // Wall time (ms) of the engine event behind the last change (of any socket).
  std::int64_t event_ms() const;
  // The oldest change since the last call (LiveRun::take_event_ms).
  std::int64_t take_event_ms();

  // Waits for the engine's thread (after an abort, or at the end of the run).
  void join();
  // Aborts a run that is on (safe stop, recorded) and waits for it.
  void stop();

 private:
  // A socket's run: its live view until it is recorded, then its record.
  nlohmann::json socket_run(const LiveRun& live);
  // A run's record as the page shows it; read once when it is finished.
  nlohmann::json record_view(db::RunId id);

  PanelSetup setup_;
  std::function<void(bool)> changed_;
  db::ResultsStore store_;
  // The batch started here last, one per socket of the station (null: the socket was left
  // empty); empty before the first start.
  std::vector<std::shared_ptr<LiveRun>> lives_;
  std::shared_ptr<LiveRun> first_;  // the first occupied socket's
  std::thread thread_;
  std::atomic<bool> thread_done_{true};
  std::map<db::RunId, nlohmann::json> finished_views_;
};

}  // namespace hilt::panel
