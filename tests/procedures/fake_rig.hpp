#pragma once
// A test double of a rig for the step engine's tests, where no real simulated world exists in this
// library: a kinematic turntable and a unit that emits real ICD frames (through the rins_io codec)
// at 200 Hz, answers commands with ACKs and reports the scheme steps on time. It has no physics:
// the asynchrony numbers come from the fake analyser of the tests. The real in-process simulated
// rig (harness/run/sim_rig) is tested end to end in tests/integration.
#include <cmath>
#include <optional>
#include <vector>

#include "procedures/engine.hpp"
#include "procedures/rig.hpp"
#include "procedures/scheme_timing.hpp"
#include "rins_io/codec.hpp"
#include "rins_io/link_pump.hpp"
#include "rins_io/stream_parser.hpp"
#include "rins_io/unit_commands.hpp"

namespace hilt::procedures::testing {

class FakeTurntable final : public turntable::Turntable {
 public:
  void connect() override { ++connects; }
  turntable::Identity identify() override { return {3, 7, "fake turntable"}; }
  void enable() override { enabled = true; }
  void disable() noexcept override {
    enabled = false;
    ++disables;
  }
  void move_to(turntable::Axis axis, double position_deg, double max_rate_dps, double) override {
    if (!enabled) throw hilt::Error("fake turntable: move while disabled");
    target[static_cast<int>(axis)] = position_deg;
    rate[static_cast<int>(axis)] = max_rate_dps;
    ++moves;
  }
  void move_axes(const std::array<double, 3>& positions_deg, const std::array<double, 3>& rate_dps,
                 const std::array<double, 3>& accel_dps2) override {
    for (int k = 0; k < 3; ++k)
      move_to(static_cast<turntable::Axis>(k), positions_deg[k], rate_dps[k], accel_dps2[k]);
  }
  void clear_fault() override { fault_code = 0; }
  void set_rate(turntable::Axis, double, double) override {}
  void stop_all() noexcept override {
    ++stops;
    target = position;
  }
  turntable::TurntableStatus status() override {
    turntable::TurntableStatus s;
    s.ready = true;
    s.remote_enabled = enabled;
    s.all_in_position = position == target;
    s.fault = fault_code != 0;
    s.fault_code = fault_code;
    for (int k = 0; k < 3; ++k) {
      s.axes[k].position_deg = position[k];
      s.axes[k].in_position = position[k] == target[k];
    }
    ++status_reads;
    return s;
  }
  void advance(double dt) {
    for (int k = 0; k < 3; ++k) {
      const double step = rate[k] * dt;
      const double diff = target[k] - position[k];
      position[k] = std::abs(diff) <= step ? target[k] : position[k] + std::copysign(step, diff);
    }
  }
  bool moving() const { return position != target; }

  std::array<double, 3> position{10, 0, 0};
  std::array<double, 3> target{10, 0, 0};
  std::array<double, 3> rate{1, 1, 1};
  bool enabled = false;
  int connects = 0, disables = 0, stops = 0, moves = 0, status_reads = 0, fault_code = 0;
};

class FakeRig final : public Rig, private Clock, private rins_io::FrameHandler {
 public:
  FakeRig()
      : command_parser_(*this), commands_([this](std::span<const std::uint8_t> frame) {
          if ((link_lost_at_s && now_ >= *link_lost_at_s) || in_cut())
            throw hilt::Error("fake link: write failed");
          command_parser_.feed(frame);
        }) {
    pump_.add_frames(commands_);
  }

  turntable::Turntable& turntable() override { return table; }
  Clock& clock() override { return *this; }
  rins_io::LinkPump& unit_stream() override { return pump_; }
  rins_io::UnitCommands& unit_commands() override { return commands_; }
  std::string description() const override { return "fake rig"; }

  double now_s() override { return now_; }
  void sleep_for(double seconds) override {
    const double end = now_ + seconds;
    while (next_frame_s_ <= end) {
      table.advance(next_frame_s_ - now_);
      now_ = next_frame_s_;
      emit_frame();
      next_frame_s_ = static_cast<double>(counter_ + 1) / rins_io::kNavRateHz;
    }
    table.advance(end - now_);
    now_ = end;
    if (on_time) on_time(now_);
  }

  FakeTurntable table;
  double true_zero_azimuth_deg = 0;      // where the table zero really points
  std::optional<double> link_lost_at_s;  // no frames from then on
  // Link cuts of a while (a drill): no frames and no writes in [from, to).
  std::vector<std::pair<double, double>> link_cuts;
  std::optional<std::uint8_t> refuse_command;
  bool corrupt_every_100th = false;
  std::function<void(double)> on_time;
  std::vector<rins_io::Command> received;
  int nav_resets = 0, stops_received = 0;
  std::optional<rins_io::SetCompensation> compensation;

 private:
  bool in_cut() const {
    for (const auto& [from, to] : link_cuts)
      if (now_ >= from && now_ < to) return true;
    return false;
  }

  void on_frame(const rins_io::RawFrame& frame) override {
    rins_io::Message m;
    if (rins_io::decode(frame.id, frame.payload, m) != rins_io::DecodeStatus::kOk) return;
    rins_io::AckResult result = rins_io::AckResult::kOk;
    if (refuse_command && *refuse_command == frame.id) {
      result = rins_io::AckResult::kOutOfRange;
    } else if (auto* s = std::get_if<rins_io::SetScheme>(&m)) {
      scheme_ = *s;
      received.emplace_back(*s);
    } else if (std::get_if<rins_io::StartScheme>(&m)) {
      scheme_start_s_ = now_;
      scheme_end_s_ = now_ + scheme_duration_s(scheme_.inner_rate_dps, scheme_.inner_cycles,
                                               scheme_.outer_rate_dps, scheme_.outer_angle_deg);
      received.emplace_back(rins_io::StartScheme{});
    } else if (std::get_if<rins_io::Stop>(&m)) {
      ++stops_received;
      scheme_end_s_ = now_;
      received.emplace_back(rins_io::Stop{});
    } else if (auto* c = std::get_if<rins_io::SetCompensation>(&m)) {
      compensation = *c;
      received.emplace_back(*c);
    } else if (auto* n = std::get_if<rins_io::NavReset>(&m)) {
      ++nav_resets;
      received.emplace_back(*n);
    }
    rins_io::encode(rins_io::Ack{frame.id, result}, pending_);
  }

  void emit_frame() {
    ++counter_;
    if (link_lost_at_s && now_ >= *link_lost_at_s) return;
    if (in_cut()) return;
    rins_io::NavFrame nav;
    nav.counter = static_cast<std::uint32_t>(counter_);
    nav.status = rins_io::kStatusNavValid;
    if (now_ < scheme_end_s_) {
      const double fraction = (now_ - scheme_start_s_) / (scheme_end_s_ - scheme_start_s_);
      const int step = fraction < 0.45 ? 1 : fraction < 0.5 ? 2 : fraction < 0.95 ? 3 : 4;
      nav.status |= rins_io::kStatusGimbalsMoving | static_cast<std::uint16_t>(step << 8);
    }
    double heading = std::fmod(table.position[0] + true_zero_azimuth_deg, 360.0);
    if (heading < 0) heading += 360;
    nav.heading_deg = heading;
    nav.pitch_deg = table.position[1] > 180 ? table.position[1] - 360 : table.position[1];
    nav.roll_deg = table.position[2] > 180 ? table.position[2] - 360 : table.position[2];
    nav.lat_deg = 40;
    nav.lon_deg = 116;
    std::vector<std::uint8_t> bytes;
    rins_io::encode(nav, bytes);
    if (corrupt_every_100th && counter_ % 100 == 0) bytes[20] ^= 0xFF;
    bytes.insert(bytes.end(), pending_.begin(), pending_.end());
    pending_.clear();
    pump_.deliver(bytes);
  }

  rins_io::StreamParser command_parser_;
  rins_io::SerialCommands commands_;
  rins_io::LinkPump pump_;
  double now_ = 0;
  double next_frame_s_ = 1.0 / rins_io::kNavRateHz;
  std::int64_t counter_ = 0;
  rins_io::SetScheme scheme_;
  double scheme_start_s_ = 0, scheme_end_s_ = -1;
  std::vector<std::uint8_t> pending_;
};

// Records what the engine records, in memory.
class MemoryRecorder final : public Recorder {
 public:
  struct StepRecord {
    int index;
    std::string name;
    StepStatus status = StepStatus::kError;
    std::string message;
    bool finished = false;
    std::vector<Judged> measurements;
  };
  std::int64_t begin_step(int index, const std::string& name) override {
    StepRecord record;
    record.index = index;
    record.name = name;
    steps.push_back(std::move(record));
    return static_cast<std::int64_t>(steps.size() - 1);
  }
  void finish_step(std::int64_t step, StepStatus status, const std::string& message) override {
    steps.at(step).status = status;
    steps.at(step).message = message;
    steps.at(step).finished = true;
  }
  void add_measurement(std::int64_t step, const Judged& judged) override {
    steps.at(step).measurements.push_back(judged);
  }
  void begin_artifact(ArtifactKind kind, const std::filesystem::path& path) override {
    begun_artifacts.emplace_back(kind, path);
  }
  void add_artifact(ArtifactKind kind, const std::filesystem::path& path,
                    const FileDigest& digest) override {
    artifacts.emplace_back(kind, path);
    digests.push_back(digest);
  }
  const Judged* find(const std::string& step_prefix, const std::string& name) const {
    for (const StepRecord& s : steps)
      if (s.name.rfind(step_prefix, 0) == 0)
        for (const Judged& j : s.measurements)
          if (j.measurement.name == name) return &j;
    return nullptr;
  }
  std::vector<StepRecord> steps;
  std::vector<std::pair<ArtifactKind, std::filesystem::path>> artifacts;
  std::vector<std::pair<ArtifactKind, std::filesystem::path>> begun_artifacts;
  std::vector<FileDigest> digests;  // of `artifacts`, as their writers hashed them
};

}  // namespace hilt::procedures::testing
