#include "procedures/engine.hpp"

#include <cmath>
#include <csignal>
#include <cstring>
#include <sstream>

#include "core/angles.hpp"
#include "core/stop_signals.hpp"
#include "procedures/mounting.hpp"
#include "procedures/scheme_timing.hpp"
#include "rins_io/messages.hpp"
#include "turntable/faults.hpp"
#include "turntable/in_position.hpp"
#include "turntable/safe_stop.hpp"

namespace hilt::procedures {

namespace {

using turntable::Axis;

// How long a retry waits for the unit to talk again and its gimbals to stop (clock time).
constexpr double kLinkBackTimeoutS = 120.0;

std::string format_s(double s) {
  std::ostringstream out;
  out.precision(3);
  out << s << " s";
  return out.str();
}

class Engine {
 public:
  Engine(const Procedure& procedure, Rig& rig, Recorder& recorder, Progress& progress,
         const EngineOptions& options)
      : procedure_(procedure),
        rig_(rig),
        recorder_(recorder),
        progress_(progress),
        options_(options),
        unit_(rig, options.command) {}

  RunResult run() {
    // Stops and disables the turntable and sends STOP to the unit on every exit path of
    // run_procedure, also when an exception escapes it.
    turntable::SafeStopGuard safe_stop(rig_.turntable(), "run",
                                       [this] { unit_.send_no_wait(rins_io::Stop{}); });
    const BatchLeave leave{options_};
    RunResult result;
    int index = 0;
    bool stop_early = false;
    for (const Step& step : procedure_.steps) {
      if (stop_early) break;
      StepResult& step_result = result.steps.emplace_back();
      step_result.name = step.name;
      step_result.type = step.type;
      // A new step's counters; the last turntable status is still where the table is.
      current_.step_index = index;
      current_.step_count = static_cast<int>(procedure_.steps.size());
      current_.step_name = step.name;
      current_.done_s = 0;
      current_.expected_s = step_duration_s(step);
      step_start_counter_ = unit_.latest() ? unit_.latest()->counter : -1;
      step_start_clock_s_ = rig_.clock().now_s();
      const std::int64_t step_id = recorder_.begin_step(index, step.name);
      progress_.step_started(update());
      try {
        if (index == 0) connect();
        if (is_table_step(step)) wait_for_batch(index);
        run_step(step, step_result);
      } catch (const std::exception& e) {
        const bool abort = dynamic_cast<const hilt::Error*>(&e) != nullptr;
        step_result.status = abort ? StepStatus::kAborted : StepStatus::kError;
        step_result.message = e.what();
        result.status = abort ? RunStatus::kAborted : RunStatus::kError;
        result.reason = "step " + std::to_string(index + 1) + " (" + step.name + "): " + e.what();
        safe_stop.stop_now("run " + std::string(to_string(result.status)));
        close_capture_after_abort(result);
        record_measurements(step_id, step_result);
        recorder_.finish_step(step_id, step_result.status, step_result.message);
        progress_.step_finished(update(), step_result.status, step_result.message);
        return result;
      }
      record_measurements(step_id, step_result);
      recorder_.finish_step(step_id, step_result.status, step_result.message);
      progress_.step_finished(update(), step_result.status, step_result.message);
      for (const auto& artifact : new_artifacts_) result.artifacts.push_back(artifact);
      new_artifacts_.clear();
      if (step_result.status == StepStatus::kFailed && result.reason.empty())
        result.reason = "step " + std::to_string(index + 1) + " (" + step.name + ") failed";
      if (step_result.status == StepStatus::kFailed && step.type == "attitude") {
        // Measuring at the wrong attitude would waste hours of rig time for nothing.
        result.reason +=
            ": the unit does not report the requested attitude (check the station's "
            "table_zero_azimuth_deg); remaining steps skipped";
        stop_early = true;
      }
      ++index;
    }
    safe_stop.stop_now("end of run");
    // A capture left open by a procedure that ends with a scheme is still kept and referenced.
    close_capture_after_abort(result);
    bool failed = false;
    for (const StepResult& s : result.steps) failed = failed || s.status == StepStatus::kFailed;
    result.status = failed ? RunStatus::kFailed : RunStatus::kPassed;
    if (!failed) result.reason.clear();
    return result;
  }

 private:
  ProgressUpdate update() {
    const auto& latest = unit_.latest();
    if (latest && step_start_counter_ >= 0)
      current_.done_s =
          static_cast<double>(latest->counter - step_start_counter_) / rins_io::kNavRateHz;
    else
      current_.done_s = rig_.clock().now_s() - step_start_clock_s_;
    current_.frames = unit_.link_stats().nav;
    current_.crc_errors = unit_.link_stats().crc_errors;
    current_.frame_loss_pct = unit_.phase_stats().frame_loss_pct();
    current_.nav = latest;
    return current_;
  }

  // A batch's run leaves the barrier however it ends: it holds the others back no more.
  struct BatchLeave {
    const EngineOptions& options;
    ~BatchLeave() {
      if (options.table_barrier) options.table_barrier->leave(options.batch_index);
    }
  };

  // The steps that move the table: in a batch they wait until every run has reached them.
  static bool is_table_step(const Step& step) {
    return std::holds_alternative<AttitudeStep>(step.params);
  }

  // Meets the batch's other runs before table step `index` (polling aborts and, on hardware,
  // reading the link meanwhile); a simulated rig's virtual time then catches up to the last run's.
  void wait_for_batch(int index) {
    TableBarrier* barrier = options_.table_barrier;
    if (!barrier) return;
    barrier->arrive(options_.batch_index, index, rig_.clock().now_s());
    std::optional<double> latest;
    while (!(latest = barrier->released(index))) {
      poll();
      rig_.wait_for_batch();
    }
    if (const double behind = *latest - rig_.clock().now_s(); behind > 0)
      rig_.clock().sleep_for(behind);
  }

  void connect() {
    turntable::Turntable& table = rig_.turntable();
    table.connect();
    const turntable::Identity id = table.identify();
    progress_.message("turntable: " + id.description + ", " + std::to_string(id.axis_count) +
                      " axes, firmware " + std::to_string(id.firmware_version));
    progress_.message("rig: " + rig_.description());
    // The unit must be talking before anything moves.
    wait_for([&] { return unit_.latest().has_value(); }, options_.link_timeout_s + 3.0,
             "the first NAV frame from the unit");
  }

  // Abort checks, run at every poll of every wait.
  void poll() {
    if (options_.stop_signal && options_.stop_signal->load() != 0)
      throw AbortError(interrupted_by(options_.stop_signal->load()));
    if (options_.abort_request)
      if (std::optional<std::string> reason = options_.abort_request()) throw AbortError(*reason);
    const double now = rig_.clock().now_s();
    for (const rins_io::LinkEvent& e : unit_.take_link_events())
      progress_.message("unit link: " + std::string(rins_io::to_string(e.kind)) + " at byte " +
                        std::to_string(e.byte_offset) + " of the unit's stream: " + e.detail);
    if (!awaiting_link_ && now - unit_.last_nav_clock_s() > options_.link_timeout_s)
      throw UnitLinkLost("unit link lost: no NAV frame for " +
                         format_s(now - unit_.last_nav_clock_s()) + " (" + rig_.description() +
                         ")");
    if (unit_.latest() && (unit_.latest()->status & rins_io::kStatusFault))
      throw AbortError("the unit reports a fault (NAV status bit 15)");
    if (now - last_turntable_poll_s_ >= options_.turntable_poll_s) {
      last_turntable_poll_s_ = now;
      const turntable::TurntableStatus status = rig_.turntable().status();
      current_.table = status;  // the panel shows the table's state
      turntable::check_no_fault(status, "turntable");
    }
    progress_.update(update());
  }

  template <class Predicate>
  void wait_for(Predicate done, double timeout_s, const std::string& what) {
    const bool ok = wait_until(
        rig_.clock(),
        [&] {
          poll();
          return done();
        },
        timeout_s, options_.poll_s);
    if (!ok) throw AbortError("timed out after " + format_s(timeout_s) + " waiting for " + what);
  }

  std::int64_t counter_now() const { return unit_.latest() ? unit_.latest()->counter : 0; }

  // Lets `seconds` of rig time pass, measured by the unit's NAV counter (so it holds at any time
  // scale of a simulated unit behind real links).
  void wait_rig_s(double seconds, const std::string& what) {
    if (seconds <= 0) return;
    const std::int64_t target = counter_now() + std::llround(seconds * rins_io::kNavRateHz);
    wait_for([&] { return counter_now() >= target; }, 2.0 * seconds + options_.link_timeout_s + 5.0,
             what);
  }

  void command(const rins_io::Command& command) {
    unit_.command(command, [this] { poll(); });
  }

  void run_step(const Step& step, StepResult& result) {
    std::visit([&](const auto& params) { run(params, result); }, step.params);
  }

  void run(const AttitudeStep& a, StepResult& result) {
    turntable::Turntable& table = rig_.turntable();
    if (!enabled_) {
      table.enable();
      enabled_ = true;
    }
    // Heading of the body y axis, positive east; the outer axis turns clockwise from the table
    // zero, whose azimuth the station knows. Pitch and roll map to the middle and inner axes.
    const double outer = wrap_360(a.heading_deg - options_.site.table_zero_azimuth_deg);
    const double middle = wrap_360(a.pitch_deg);
    const double inner = wrap_360(a.roll_deg);
    const std::array<double, 3> target = {outer, middle, inner};
    // One simultaneous move (one execute); every axis is checked against the station's limits
    // before anything is written.
    table.move_axes(target, {a.max_rate_dps, a.max_rate_dps, a.max_rate_dps},
                    {a.accel_dps2, a.accel_dps2, a.accel_dps2});
    turntable::InPositionWait in_position;
    in_position.poll_s = options_.poll_s;
    in_position.on_status = [this](const turntable::TurntableStatus&) { poll(); };
    if (!turntable::wait_in_position(table, rig_.clock(), target, a.timeout_s, in_position))
      throw AbortError("timed out after " + format_s(a.timeout_s) +
                       " waiting for the turntable in position");
    wait_rig_s(a.settle_s, "the attitude to settle");
    unit_.start_collecting();
    wait_rig_s(options_.attitude_average_s, "NAV frames for the attitude check");
    const std::vector<rins_io::NavSample> samples = unit_.stop_collecting();
    if (samples.empty()) throw AbortError("no NAV frames for the attitude check");
    double sin_h = 0, cos_h = 0, pitch = 0, roll_sin = 0, roll_cos = 0;
    for (const rins_io::NavSample& s : samples) {
      sin_h += std::sin(s.heading_deg * kDegToRad);
      cos_h += std::cos(s.heading_deg * kDegToRad);
      pitch += s.pitch_deg;
      roll_sin += std::sin(s.roll_deg * kDegToRad);
      roll_cos += std::cos(s.roll_deg * kDegToRad);
    }
    const double heading = std::atan2(sin_h, cos_h) * kRadToDeg;
    const double roll = std::atan2(roll_sin, roll_cos) * kRadToDeg;
    pitch /= static_cast<double>(samples.size());
    // The unit stands on the table at its socket's mounting.
    const Attitude want =
        mounted_attitude({a.heading_deg, a.pitch_deg, a.roll_deg}, options_.mounting);
    MeasuredSet set;
    set.add(measurement::kHeadingError, wrap_180(heading - want.heading_deg));
    set.add(measurement::kPitchError, pitch - want.pitch_deg);
    set.add(measurement::kRollError, wrap_180(roll - want.roll_deg));
    std::vector<Limit> limits;
    for (const MeasurementInfo& m :
         {measurement::kHeadingError, measurement::kPitchError, measurement::kRollError})
      limits.push_back(
          {std::string(m.name), -a.tolerance_deg, a.tolerance_deg, std::nullopt, {}, {}});
    result.measurements = judge_all(set, limits);
    result.status =
        overall(result.measurements) == Verdict::kFail ? StepStatus::kFailed : StepStatus::kPassed;
    if (result.status == StepStatus::kFailed) {
      std::ostringstream msg;
      msg << "unit reports heading " << wrap_360(heading) << ", pitch " << pitch << ", roll "
          << roll << " deg; requested " << a.heading_deg << ", " << a.pitch_deg << ", "
          << a.roll_deg << " within " << a.tolerance_deg << " deg";
      if (!options_.mounting.is_zero())
        msg << " (expected " << want.heading_deg << ", " << want.pitch_deg << ", " << want.roll_deg
            << " with the socket's mounting)";
      result.message = msg.str();
    }
  }

  void run(const NavResetStep& n, StepResult& result) {
    rins_io::NavReset reset;
    reset.lat_deg = n.lat_deg.value_or(options_.site.lat_deg);
    reset.lon_deg = n.lon_deg.value_or(options_.site.lon_deg);
    reset.height_m = static_cast<float>(n.height_m.value_or(options_.site.height_m));
    command(reset);
    last_nav_reset_ = reset;
    last_nav_settle_s_ = n.settle_s;
    wait_rig_s(n.settle_s, "the navigation reset to settle");
    std::ostringstream msg;
    msg << "lat " << reset.lat_deg << " deg, lon " << reset.lon_deg << " deg, height "
        << reset.height_m << " m";
    result.message = msg.str();
    result.status = StepStatus::kDone;
  }

  void open_phase_capture() {
    if (unit_.capturing()) return;
    const bool verify = compensated_;
    int& count = verify ? verify_captures_ : measure_captures_;
    ++count;
    capture_kind_ = verify ? ArtifactKind::kVerifyCapture : ArtifactKind::kCapture;
    std::string name(to_string(capture_kind_));  // capture.rins, capture-verify-2.rins, ...
    if (count > 1) name += "-" + std::to_string(count);
    const std::filesystem::path path = options_.capture_dir / (name + ".rins");
    unit_.open_capture(path);
    recorder_.begin_artifact(capture_kind_, path);
  }

  std::filesystem::path close_phase_capture(const std::string& end_reason = "complete") {
    const std::optional<ClosedCapture> closed = unit_.close_capture(end_reason);
    if (!closed) throw hilt::Error("nothing was captured for this step");
    recorder_.add_artifact(capture_kind_, closed->path, closed->digest);
    new_artifacts_.emplace_back(capture_kind_, closed->path);
    return closed->path;
  }

  void close_capture_after_abort(RunResult& result) noexcept {
    try {
      if (!unit_.capturing()) return;
      const std::filesystem::path path =
          close_phase_capture(result.reason.empty() ? "end of run" : "aborted: " + result.reason);
      (void)path;
    } catch (...) {
    }
    for (const auto& artifact : new_artifacts_) result.artifacts.push_back(artifact);
    new_artifacts_.clear();
  }

  // One SET_SCHEME + START_SCHEME at `rate` with `cycles`, and the wait for its end.
  void run_one_scheme(const SchemeParams& s, double rate, int cycles) {
    rins_io::SetScheme set;
    set.inner_rate_dps = static_cast<float>(rate);
    set.inner_cycles = static_cast<std::uint16_t>(cycles);
    set.outer_rate_dps = static_cast<float>(s.outer_rate_dps);
    set.outer_angle_deg = static_cast<float>(s.outer_angle_deg);
    command(set);
    command(rins_io::StartScheme{});
    std::ostringstream what;
    what << "the scheme at " << rate << " deg/s";
    wait_for([&] { return unit_.latest() && unit_.latest()->scheme_step() != 0; },
             options_.link_timeout_s + 5.0, "the unit to start " + what.str());
    const double expected = scheme_duration_s(rate, cycles, s.outer_rate_dps, s.outer_angle_deg);
    wait_for(
        [&] {
          const rins_io::NavSample& n = *unit_.latest();
          return n.scheme_step() == 0 && !(n.status & rins_io::kStatusGimbalsMoving);
        },
        1.5 * expected + 60.0, "the end of " + what.str());
  }

  void run_scheme(const SchemeParams& s) {
    open_phase_capture();
    for (double rate : s.inner_rates_dps) {
      wait_rig_s(s.rest_s, "the rest before the scheme");
      run_one_scheme(s, rate, s.cycles);
    }
  }

  // The estimate of the open capture phase's data so far (the same analyser as the estimate step,
  // on the synced file).
  MeasuredSet estimate_so_far() {
    const std::filesystem::path path = unit_.sync_capture();
    if (options_.analyser) return options_.analyser(path);
    MeasuredSet none;
    none.missing_reasons.push_back("no analyser configured");
    return none;
  }

  // A precision-targeted scheme: blocks of one cycle at every rate, each followed by a rest (the
  // last flip's data after it, and the next block's first rest) and an estimate of the data so
  // far, until every target standard error is met or max_cycles blocks have run. The stopping rule
  // reads standard errors only, never the estimates or their verdicts. Returns the blocks run and
  // the standard errors reached, judged against the targets.
  std::vector<Judged> run_targeted_scheme(const SchemeParams& s) {
    open_phase_capture();
    std::vector<Judged> judged;
    for (int block = 1; block <= s.max_cycles; ++block) {
      for (std::size_t i = 0; i < s.inner_rates_dps.size(); ++i) {
        if (block == 1 || i > 0) wait_rig_s(s.rest_s, "the rest before the scheme");
        run_one_scheme(s, s.inner_rates_dps[i], 1);
      }
      wait_rig_s(s.rest_s, "the rest after the block");
      judged = judge_targets(s, estimate_so_far(), block);
      const bool met = overall(judged) != Verdict::kFail;
      progress_.message(describe_block(judged, block, s.max_cycles, met));
      if (met) break;
    }
    return judged;
  }

  // The blocks run (data) and each target's standard error with the target as its limit.
  static std::vector<Judged> judge_targets(const SchemeParams& s, const MeasuredSet& so_far,
                                           int blocks) {
    MeasuredSet set;
    std::vector<Limit> limits;
    for (const StderrTarget& t : s.target_stderr) {
      const MeasurementInfo& info = *stderr_measurement(t.measurement);
      const Measured* m = so_far.find(t.measurement);
      if (m && m->std_error && std::isfinite(*m->std_error))
        set.add(info, *m->std_error);
      else
        set.missing_by_name.emplace_back(
            info.name, m ? "no standard error" : so_far.why_missing(t.measurement));
      limits.push_back(
          {std::string(info.name), std::nullopt, t.max_stderr, std::nullopt, {}, t.pos});
    }
    set.add(measurement::kBlocks, blocks);
    return judge_all(set, limits);
  }

  static std::string describe_block(const std::vector<Judged>& judged, int blocks, int max_blocks,
                                    bool met) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "block " << blocks << " of at most " << max_blocks << ":";
    const char* sep = " ";
    for (const Judged& j : judged) {
      if (!j.measurement.high) continue;
      msg << sep << j.measurement.name << ' ';
      if (std::isnan(j.measurement.value))
        msg << "not measured";
      else
        msg << j.measurement.value << ' ' << j.measurement.unit;
      msg << " (target " << *j.measurement.high << ")";
      sep = ", ";
    }
    msg << (met ? ": targets met" : blocks == max_blocks ? ": targets NOT met at max_cycles" : "");
    return msg.str();
  }

  void run(const SchemeStep& s, StepResult& result) {
    if (!s.scheme.targeted()) {
      with_retries(s.scheme, result, [&] { run_scheme(s.scheme); });
      result.status = StepStatus::kDone;
      note_attempts(result);
      return;
    }
    with_retries(s.scheme, result, [&] { result.measurements = run_targeted_scheme(s.scheme); });
    const bool met = overall(result.measurements) != Verdict::kFail;
    result.status = met ? StepStatus::kPassed : StepStatus::kFailed;
    const Measurement* blocks = nullptr;
    for (const Judged& j : result.measurements)
      if (j.measurement.name == measurement::kBlocks.name) blocks = &j.measurement;
    std::ostringstream msg;
    msg << (met ? "precision targets met after " : "precision targets NOT met after ")
        << (blocks ? blocks->value : 0) << " of at most " << s.scheme.max_cycles << " blocks";
    if (!met) {
      msg << ":";
      for (const Judged& j : result.measurements)
        if (j.measurement.verdict == Verdict::kFail) msg << ' ' << j.measurement.name;
    }
    result.message = msg.str();
    note_attempts(result);
  }

  // Runs `attempt` (a scheme into the phase's capture) under the step's retry policy: an attempt
  // that ends with the unit link lost or the unit restarted, when the policy names that reason and
  // attempts remain, is recorded, its capture closed and kept, the unit brought back to rest, and
  // the scheme run again into a new capture. Anything else propagates as before.
  template <class Attempt>
  void with_retries(const SchemeParams& s, StepResult& result, Attempt attempt) {
    for (int number = 1;; ++number) {
      std::string reason;
      try {
        attempt();
        if (s.retry.attempts > 1) add_attempt(result, {number, "", "completed"});
        return;
      } catch (const UnitLinkLost& e) {
        if (number >= s.retry.attempts || !s.retry.retries(kRetryUnitLinkLost)) throw;
        reason = kRetryUnitLinkLost;
        add_attempt(result, {number, reason, e.what()});
      } catch (const UnitRestarted& e) {
        if (number >= s.retry.attempts || !s.retry.retries(kRetryUnitRestart)) throw;
        reason = kRetryUnitRestart;
        add_attempt(result, {number, reason, e.what()});
      }
      progress_.message("attempt " + std::to_string(number) + " of at most " +
                        std::to_string(s.retry.attempts) + " ended (" + reason +
                        "): running the scheme again");
      recover_for_retry(number, reason);
    }
  }

  void add_attempt(StepResult& result, StepAttempt attempt) {
    result.attempts.push_back(std::move(attempt));
  }

  // A step that was retried says so: the data measurement `attempts` and, in its message, why each
  // attempt but the last ended (recorded with the step, so `hilt show`, the report and JUnit have
  // them).
  static void note_attempts(StepResult& result) {
    if (result.attempts.size() < 2) return;
    std::string text;
    for (const StepAttempt& a : result.attempts)
      if (!a.retried.empty())
        text += (text.empty() ? "" : "; ") + std::string("attempt ") + std::to_string(a.number) +
                " retried (" + a.retried + "): " + a.message;
    result.message += (result.message.empty() ? "" : "; ") + text;
    result.measurements.push_back(Judged::of(
        {"attempts", static_cast<double>(result.attempts.size()), "", std::nullopt, false}));
  }

  // After an attempt that ended on the unit's side: its capture closed and kept (recorded as an
  // artifact: the raw data of what happened), the link back (a NAV frame newer than the last),
  // the unit's scheme stopped and its gimbals at rest; a restarted unit gets its navigation reset
  // and its compensation again, which the restart lost.
  void recover_for_retry(int number, const std::string& reason) {
    if (unit_.capturing())
      close_phase_capture("attempt " + std::to_string(number) + " ended: " + reason);
    const double last_frame_s = unit_.last_nav_clock_s();
    awaiting_link_ = true;
    try {
      wait_for([&] { return unit_.last_nav_clock_s() > last_frame_s; },
               kLinkBackTimeoutS + options_.link_timeout_s, "the unit link to come back");
    } catch (...) {
      awaiting_link_ = false;
      throw;
    }
    awaiting_link_ = false;
    command(rins_io::Stop{});
    wait_for(
        [&] {
          const rins_io::NavSample& n = *unit_.latest();
          return n.scheme_step() == 0 && !(n.status & rins_io::kStatusGimbalsMoving);
        },
        kLinkBackTimeoutS, "the unit's gimbals at rest before the next attempt");
    if (reason == kRetryUnitRestart) {
      if (last_nav_reset_) {
        command(*last_nav_reset_);
        wait_rig_s(last_nav_settle_s_, "the navigation reset to settle");
      }
      if (compensation_applied_ && last_compensation_) command(*last_compensation_);
    }
  }

  MeasuredSet analyse_phase() {
    const PhaseStats stats = unit_.phase_stats();
    const std::filesystem::path path = close_phase_capture();
    MeasuredSet set = options_.analyser ? options_.analyser(path) : MeasuredSet{};
    if (!options_.analyser) set.missing_reasons.push_back("no analyser configured");
    // The live link statistics of the phase replace those of the file analysis, which has no
    // notion of frames lost before the first or after the last frame it sees.
    std::erase_if(set.values, [](const Measured& m) {
      return m.name == measurement::kNavFrames.name || m.name == measurement::kFrameLossPct.name ||
             m.name == measurement::kCrcErrorPct.name || m.name == measurement::kCounterGaps.name;
    });
    set.add(measurement::kNavFrames, static_cast<double>(stats.nav));
    set.add(measurement::kFrameLossPct, stats.frame_loss_pct());
    set.add(measurement::kCrcErrorPct, stats.crc_error_pct());
    set.add(measurement::kCounterGaps, static_cast<double>(stats.counter_gaps));
    return set;
  }

  void judge_into(const MeasuredSet& set, const std::vector<Limit>& limits, StepResult& result,
                  const std::vector<Judged>& more = {}) {
    result.measurements = judge_all(set, limits);
    result.measurements.insert(result.measurements.end(), more.begin(), more.end());
    const Verdict verdict = overall(result.measurements);
    result.status = verdict == Verdict::kFail   ? StepStatus::kFailed
                    : verdict == Verdict::kPass ? StepStatus::kPassed
                                                : StepStatus::kDone;
    std::string failed;
    for (const Judged& j : result.measurements)
      if (j.measurement.verdict == Verdict::kFail)
        failed += (failed.empty() ? "" : ", ") + j.measurement.name;
    if (!failed.empty()) result.message = "failed: " + failed;
  }

  void run(const EstimateStep& e, StepResult& result) {
    last_estimate_ = analyse_phase();
    judge_into(last_estimate_, e.limits, result);
  }

  void run(const CompensateStep&, StepResult& result) {
    const Measured* ge = last_estimate_.find(measurement::kDtGe.name);
    const Measured* ga = last_estimate_.find(measurement::kDtGa.name);
    compensated_ = true;
    if (!ge || !ga || std::isnan(ge->value) || std::isnan(ga->value)) {
      result.status = StepStatus::kFailed;
      result.message = std::string("no estimate of ") + (!ge ? "dt_ge" : "dt_ga") +
                       " to compensate; compensation not applied";
      compensation_applied_ = false;
      return;
    }
    if (std::abs(ge->value) > rins_io::kMaxCompensationS ||
        std::abs(ga->value) > rins_io::kMaxCompensationS) {
      result.status = StepStatus::kFailed;
      result.message = "estimates beyond the unit's +-10 ms compensation range; not applied";
      compensation_applied_ = false;
      return;
    }
    last_compensation_ = rins_io::SetCompensation{ge->value, ga->value};
    command(*last_compensation_);
    compensation_applied_ = true;
    MeasuredSet set;
    set.add(measurement::kEncoderDelay, ge->value);
    set.add(measurement::kAccelDelay, ga->value);
    result.measurements = judge_all(set, {});
    result.status = StepStatus::kDone;
    std::ostringstream msg;
    msg << "SET_COMPENSATION encoder " << ge->value << " s, accelerometer " << ga->value << " s";
    result.message = msg.str();
  }

  void run(const VerifyStep& v, StepResult& result) {
    if (!compensation_applied_) {
      result.status = StepStatus::kSkipped;
      result.message = "skipped: compensation was not applied";
      return;
    }
    std::vector<Judged> precision;
    with_retries(v.scheme, result, [&] {
      if (v.scheme.targeted())
        precision = run_targeted_scheme(v.scheme);
      else
        run_scheme(v.scheme);
    });
    judge_into(analyse_phase(), v.limits, result, precision);
    note_attempts(result);
  }

  void run(const WaitStep& w, StepResult& result) {
    wait_rig_s(w.duration_s, "the end of the wait");
    result.status = StepStatus::kDone;
  }

  void run(const PromptStep& p, StepResult& result) {
    if (!options_.prompt) {
      result.status = StepStatus::kSkipped;
      result.message = "not interactive: \"" + p.message + "\" not asked";
      return;
    }
    if (options_.prompt(p.message) == PromptAnswer::kAbort)
      throw AbortError("the operator stopped the run at \"" + p.message + "\"");
    result.status = StepStatus::kDone;
    result.message = "confirmed: " + p.message;
  }

  void record_measurements(std::int64_t step_id, const StepResult& result) {
    for (const Judged& j : result.measurements) recorder_.add_measurement(step_id, j);
  }

  const Procedure& procedure_;
  Rig& rig_;
  Recorder& recorder_;
  Progress& progress_;
  const EngineOptions& options_;
  UnitSession unit_;
  ProgressUpdate current_;
  std::int64_t step_start_counter_ = -1;
  double step_start_clock_s_ = 0;
  double last_turntable_poll_s_ = -1e300;
  bool enabled_ = false;
  bool compensated_ = false;
  bool compensation_applied_ = false;
  // What a retry after a unit restart sends again, and the step the attempts belong to.
  std::optional<rins_io::NavReset> last_nav_reset_;
  double last_nav_settle_s_ = 0;
  std::optional<rins_io::SetCompensation> last_compensation_;
  bool awaiting_link_ = false;  // a retry waits for the link: its silence is expected
  int measure_captures_ = 0, verify_captures_ = 0;
  ArtifactKind capture_kind_ = ArtifactKind::kCapture;
  MeasuredSet last_estimate_;
  std::vector<std::pair<ArtifactKind, std::filesystem::path>> new_artifacts_;
};

}  // namespace

RunResult run_procedure(const Procedure& procedure, Rig& rig, Recorder& recorder,
                        Progress& progress, const EngineOptions& options) {
  Engine engine(procedure, rig, recorder, progress, options);
  return engine.run();
}

std::vector<std::string> RunResult::marginal() const {
  std::vector<std::string> names;
  for (const StepResult& step : steps)
    for (const Judged& j : step.measurements)
      if (j.measurement.verdict == Verdict::kMarginal)
        names.push_back(step.name + ": " + j.measurement.name);
  return names;
}

}  // namespace hilt::procedures
