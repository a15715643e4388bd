#pragma once
// The step engine: runs a validated procedure on a Rig, records every step, measurement and
// artifact as it completes, and leaves the rig safe on every exit path.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/artifact_kind.hpp"
#include "core/error.hpp"
#include "core/file_digest.hpp"
#include "core/mounting.hpp"
#include "core/site.hpp"
#include "core/verdict.hpp"
#include "procedures/measurements.hpp"
#include "procedures/procedure.hpp"
#include "procedures/rig.hpp"
#include "procedures/table_barrier.hpp"
#include "procedures/unit_session.hpp"
#include "rins_io/nav_sample.hpp"
#include "turntable/turntable.hpp"

namespace hilt::procedures {

// A step ends kPassed, kFailed, kDone, kSkipped, kAborted or kError, a run kPassed, kFailed,
// kAborted or kError (hilt::StepStatus, hilt::RunStatus in core/verdict.hpp).

// Where the engine's records go (the results database in hilt; a test double in tests). Each call
// is committed when it returns, so a killed run keeps everything recorded before.
// One attempt of a step with a retry policy (docs/procedures.md, "Retries"): `retried` names the
// reason it ended and was run again (unit_link_lost, unit_restart); empty for the last attempt,
// which ended as the step did.
struct StepAttempt {
  int number = 1;
  std::string retried;
  std::string message;
};

class Recorder {
 public:
  virtual ~Recorder() = default;
  virtual std::int64_t begin_step(int index, const std::string& name) = 0;
  virtual void finish_step(std::int64_t step, StepStatus status, const std::string& message) = 0;
  virtual void add_measurement(std::int64_t step, const Judged& judged) = 0;
  // A file is being written (a capture as it opens): recorded at once so that a run killed before
  // it closes still names its raw data. add_artifact for the same path completes it.
  virtual void begin_artifact(ArtifactKind kind, const std::filesystem::path& path) = 0;
  // kind: kCapture (before compensation), kVerifyCapture (after); the file is complete, `digest`
  // its size and sha256 as its writer hashed it (nobody reads the file again for them).
  virtual void add_artifact(ArtifactKind kind, const std::filesystem::path& path,
                            const FileDigest& digest) = 0;
};

struct ProgressUpdate {
  int step_index = 0;  // 0-based
  int step_count = 0;
  std::string step_name;
  double done_s = 0;      // rig time since the step started (from the NAV counter)
  double expected_s = 0;  // expected rig time of the step (0: unknown / instant)
  std::uint64_t frames = 0;
  std::uint64_t crc_errors = 0;
  double frame_loss_pct = 0;  // NAV frames missing from the counter sequence since the phase began
  std::optional<rins_io::NavSample> nav;            // the newest NAV frame, once one has arrived
  std::optional<turntable::TurntableStatus> table;  // the last turntable status polled
};

// Progress of a run (terminal bar or log lines in hilt; nothing in tests). update() is called at
// every poll: implementations throttle.
class Progress {
 public:
  virtual ~Progress() = default;
  virtual void step_started(const ProgressUpdate&) {}
  virtual void update(const ProgressUpdate&) {}
  virtual void step_finished(const ProgressUpdate&, StepStatus, const std::string& /*message*/) {}
  virtual void message(const std::string&) {}
};

enum class PromptAnswer { kContinue, kAbort };
using PromptHandler = std::function<PromptAnswer(const std::string& message)>;
// Analyses a capture file (hilt::estimation in hilt): the closed capture of a phase for the
// estimate and verify steps, and the open one (synced: the data so far) after each block of a
// precision-targeted scheme, so one function answers both (an incremental analyser may keep what
// it read of the same path before). Frame statistics are added by the engine from the live stream;
// the analyser gives the asynchrony measurements with their standard errors.
using Analyser = std::function<MeasuredSet(const std::filesystem::path& capture)>;

struct EngineOptions {
  Site site;  // NAV_RESET position and the table zero's azimuth (from the station)
  std::filesystem::path capture_dir = ".";
  Analyser analyser;
  PromptHandler prompt;  // empty: not interactive, prompts are skipped
  // Set (to the signal number) by a signal handler: the run aborts at the next poll.
  const std::atomic<int>* stop_signal = nullptr;
  // Polled with the signal: a reason (an operator's abort from a panel) aborts the run with it.
  std::function<std::optional<std::string>()> abort_request;
  double link_timeout_s = 2.0;      // no NAV frame for this long (clock time): link lost
  double poll_s = 0.05;             // clock time between polls of a wait
  double turntable_poll_s = 0.5;    // clock time between turntable fault checks
  double attitude_average_s = 1.0;  // rig time of NAV frames averaged for the attitude check
  CommandOptions command;
  // The unit's socket on the table (a batch fixture's drawing): the attitude checks judge the unit
  // against the step's attitude composed with it. Zero: the unit stands as the table.
  Mounting mounting;
  // The runs of a batch meet at each table step (docs/batch.md); none: a run on its own.
  TableBarrier* table_barrier = nullptr;
  int batch_index = 0;  // this run's place in the barrier
};

struct StepResult {
  std::string name;
  std::string type;
  StepStatus status = StepStatus::kDone;
  std::string message;
  std::vector<Judged> measurements;
  std::vector<StepAttempt> attempts;  // of a step with a retry policy, in order
};

struct RunResult {
  RunStatus status = RunStatus::kPassed;
  std::string reason;  // why it failed or aborted
  std::vector<StepResult> steps;
  std::vector<std::pair<ArtifactKind, std::filesystem::path>> artifacts;
  // "STEP: NAME" of every marginal measurement, in order: a passed run with any is PASS, marked
  // marginal.
  std::vector<std::string> marginal() const;
};

// An abort of the run (signal, fault, lost link, timeout, operator): the run ends `aborted`.
class AbortError : public hilt::Error {
 public:
  using hilt::Error::Error;
};

// Runs the procedure. Never leaves the rig moving: on every exit path the turntable is stopped and
// disabled and STOP is sent to the unit. Exceptions of the rig and the recorder during a step end
// the run as aborted (hilt::Error) or error (anything else) with the reason; they are not rethrown.
RunResult run_procedure(const Procedure& procedure, Rig& rig, Recorder& recorder,
                        Progress& progress, const EngineOptions& options);

}  // namespace hilt::procedures
