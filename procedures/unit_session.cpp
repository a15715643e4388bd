#include "procedures/unit_session.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::procedures {

double PhaseStats::frame_loss_pct() const noexcept {
  if (first_counter < 0 || last_counter < first_counter) return 0;
  const double expected = static_cast<double>(last_counter - first_counter + 1);
  const double lost = expected - static_cast<double>(nav);
  return lost > 0 ? 100.0 * lost / expected : 0.0;
}

double PhaseStats::crc_error_pct() const noexcept {
  const double candidates = static_cast<double>(nav + crc_errors);
  return candidates > 0 ? 100.0 * static_cast<double>(crc_errors) / candidates : 0.0;
}

UnitSession::UnitSession(Rig& rig, CommandOptions options)
    : rig_(rig), options_(options), parser_(*this) {
  rig_.set_unit_sink(this);
  last_nav_clock_s_ = rig_.clock().now_s();
}

UnitSession::~UnitSession() { rig_.set_unit_sink(nullptr); }

void UnitSession::on_bytes(std::span<const std::uint8_t> bytes) {
  if (capture_) {
    chunk_start_ = capture_->bytes();
    capture_->write(bytes);
    capture_->tick();
  }
  const rins::LinkStats before = parser_.stats();
  parser_.feed(bytes);
  if (capture_) {
    const rins::LinkStats& now = parser_.stats();
    phase_.crc_errors += now.crc_errors - before.crc_errors;
    phase_.counter_gaps += now.counter_gaps - before.counter_gaps;
  }
  if (!fault_.empty()) throw hilt::Error(std::exchange(fault_, std::string()));
}

std::string UnitSession::unit_time_text() const {
  if (!latest_) return "before the first NAV frame";
  char text[96];
  std::snprintf(text, sizeof text, "at unit time %.3f s (counter %lld)", latest_->time_s,
                static_cast<long long>(latest_->counter));
  return text;
}

void UnitSession::note_in_capture(std::uint64_t byte_offset, const std::string& kind,
                                  const std::string& detail) {
  if (!capture_) return;
  capture_events_.events.push_back({byte_offset, kind, detail});
  capture_->set_link_report(capture_events_);  // in the sidecar at the next sync or the close
}

void UnitSession::on_link_event(const rins::LinkEvent& event) {
  note_in_capture(capture_ ? capture_->bytes() : 0, event.kind, event.detail);
  if (event.kind == "link_lost" && capture_) {
    throw hilt::Error("unit link lost " + unit_time_text() + " (" + event.detail +
                      ") while capturing " + capture_->path().filename().string() +
                      ": the capture has lost data from there (it is kept up to that point)");
  }
}

void UnitSession::on_frame(const rins::RawFrame& frame) {
  if (frame.id == static_cast<std::uint8_t>(rins::MessageId::kNav) && frame.payload.size() == 84) {
    const rins::NavFrame nav = rins::decode_nav(frame.payload.first<84>());
    if (continuity_.step(nav.counter) == rins::CounterStep::kRestart && fault_.empty()) {
      const std::uint32_t before = continuity_.restart_before();
      char where[128];
      std::snprintf(where, sizeof where,
                    "after counter %u (unit time %.3f s), counting again from %u", before,
                    before / rins::kNavRateHz, continuity_.restart_first());
      note_in_capture(chunk_start_, "unit_restart",
                      std::string("cycle counter began again ") + where);
      fault_ = std::string("the unit restarted ") + where +
               ": its navigation, compensation and scheme began again, so nothing measured "
               "across the restart holds" +
               (capture_ ? " (" + capture_->path().filename().string() + " is kept up to there)"
                         : std::string());
    }
    latest_ = rins::to_sample(nav, unwrapper_.unwrap(nav.counter));
    last_nav_clock_s_ = rig_.clock().now_s();
    if (capture_) {
      ++phase_.nav;
      if (phase_.first_counter < 0) phase_.first_counter = latest_->counter;
      phase_.last_counter = latest_->counter;
    }
    if (collecting_) collected_.push_back(*latest_);
    return;
  }
  if (frame.id == static_cast<std::uint8_t>(rins::MessageId::kAck) && frame.payload.size() == 2) {
    acks_[frame.payload[0]] = static_cast<rins::AckResult>(frame.payload[1]);
  }
}

void UnitSession::command(const rins::Command& command, const std::function<void()>& poll) {
  const std::uint8_t id = rins::message_id(command);
  const std::string name(rins::message_name(id));
  std::vector<std::uint8_t> frame;
  rins::encode(command, frame);
  for (int attempt = 1; attempt <= options_.tries; ++attempt) {
    acks_[id].reset();
    rig_.send_to_unit(frame);
    const bool acked = wait_until(
        rig_.clock(),
        [&] {
          if (poll) poll();
          return acks_[id].has_value();
        },
        options_.ack_timeout_s, 0.005);
    if (!acked) continue;
    const rins::AckResult result = *acks_[id];
    if (result == rins::AckResult::kOk) return;
    throw hilt::Error("the unit refused " + name + ": " +
                      std::string(rins::ack_result_text(result)));
  }
  throw hilt::Error("no ACK from the unit to " + name + " after " + std::to_string(options_.tries) +
                    " tries of " + std::to_string(options_.ack_timeout_s).substr(0, 4) + " s");
}

void UnitSession::send_no_wait(const rins::Command& command) noexcept {
  try {
    std::vector<std::uint8_t> frame;
    rins::encode(command, frame);
    rig_.send_to_unit(frame);
  } catch (...) {
  }
}

void UnitSession::open_capture(const std::filesystem::path& path) {
  if (capture_) close_capture();
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (ec)
    throw hilt::Error("cannot create directory " + path.parent_path().string() + ": " +
                      ec.message());
  capture_ = std::make_unique<rins::CaptureWriter>(path, rig_.description());
  capture_events_ = {};
  phase_ = {};
  phase_start_stats_ = parser_.stats();
}

std::optional<std::filesystem::path> UnitSession::close_capture(const std::string& end_reason) {
  if (!capture_) return std::nullopt;
  std::unique_ptr<rins::CaptureWriter> capture = std::move(capture_);
  rins::LinkStats stats = parser_.stats();  // of the phase
  stats.nav -= phase_start_stats_.nav;
  stats.other -= phase_start_stats_.other;
  stats.crc_errors -= phase_start_stats_.crc_errors;
  stats.bytes_skipped -= phase_start_stats_.bytes_skipped;
  stats.counter_gaps -= phase_start_stats_.counter_gaps;
  stats.bytes -= phase_start_stats_.bytes;
  capture->set_stats(stats);
  capture->close(end_reason);
  return capture->path();
}

std::filesystem::path UnitSession::sync_capture() {
  if (!capture_) throw hilt::Error("no capture is open");
  capture_->sync();
  return capture_->path();
}

std::vector<rins::NavSample> UnitSession::stop_collecting() {
  collecting_ = false;
  return std::move(collected_);
}

}  // namespace hilt::procedures
