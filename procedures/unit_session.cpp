#include "procedures/unit_session.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::procedures {

double PhaseStats::frame_loss_pct() const noexcept {
  std::uint64_t expected = earlier_streams_expected;
  if (first_counter >= 0 && last_counter >= first_counter)
    expected += static_cast<std::uint64_t>(last_counter - first_counter + 1);
  if (expected == 0) return 0;
  const double lost = static_cast<double>(expected) - static_cast<double>(nav);
  return lost > 0 ? 100.0 * lost / static_cast<double>(expected) : 0.0;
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
  // The link's report is a copy that grows with its events: taken when it has new events, and
  // for the open capture's sidecar a few times a second (it is written once a second).
  constexpr double kReportPeriodS = 0.25;
  const bool new_events = rig_.unit_link_events_noted() > link_events_seen_;
  const double now = rig_.clock().now_s();
  const bool refresh = capture_ && now - link_report_clock_s_ >= kReportPeriodS;
  const rins::LinkReport link =
      new_events || refresh ? rig_.unit_link_report() : rins::LinkReport{};
  if (capture_) {
    chunk_start_ = capture_->bytes();
    capture_->write(bytes);
    if (new_events || refresh) {
      capture_->set_stats(phase_frame_stats());
      set_capture_report(link);
      link_report_clock_s_ = now;
    }
    capture_->tick();
  }
  // The link's events sit at byte offsets of the stream: a unit restart (or a counter jump)
  // starts a new stream right there, so the chunk is parsed in pieces around them.
  const std::uint64_t start = parser_.stats().bytes, end = start + bytes.size();
  std::size_t done = 0;
  for (; link_events_seen_ < link.events.size(); ++link_events_seen_) {
    const rins::LinkEvent& e = link.events[link_events_seen_];
    if (e.byte_offset > end) break;  // its bytes come in a later chunk
    const std::size_t cut = static_cast<std::size_t>(std::max(e.byte_offset, start + done) - start);
    feed(bytes.subspan(done, cut - done));
    done = cut;
    link_events_.push_back(e);
    if (e.kind == "unit_restart") link_saw_restart_ = true;
    if (e.kind == "unit_restart" || e.kind == "counter_jump") new_stream();
  }
  feed(bytes.subspan(done));
}

void UnitSession::feed(std::span<const std::uint8_t> bytes) {
  const rins::LinkStats before = parser_.stats();
  parser_.feed(bytes);
  if (capture_) {
    const rins::LinkStats& now = parser_.stats();
    phase_.crc_errors += now.crc_errors - before.crc_errors;
    phase_.counter_gaps += now.counter_gaps - before.counter_gaps;
  }
  if (!fault_.empty()) throw UnitRestarted(std::exchange(fault_, std::string()));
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
  set_capture_report(last_link_);  // in the sidecar at the next sync or the close
}

// The sidecar's link report: the link's own since the capture opened (a line lost and back, the
// Modbus link's counters and restarts) and what the session saw in the stream (a counter restart).
void UnitSession::set_capture_report(const rins::LinkReport& link_now) {
  last_link_ = link_now;
  rins::LinkReport report = phase_link_report(link_now);
  report.events.insert(report.events.end(), capture_events_.events.begin(),
                       capture_events_.events.end());
  std::stable_sort(report.events.begin(), report.events.end(),
                   [](const rins::LinkEvent& a, const rins::LinkEvent& b) {
                     return a.byte_offset < b.byte_offset;
                   });
  capture_->set_link_report(report);
}

// The link's report holds the event (its sidecar entry); here the run stops if it cost data.
void UnitSession::on_link_event(const rins::LinkEvent& event) {
  if (event.kind == "link_lost" && capture_) {
    throw UnitLinkLost("unit link lost " + unit_time_text() + " (" + event.detail +
                       ") while capturing " + capture_->path().filename().string() +
                       ": the capture has lost data from there (it is kept up to that point)");
  }
}

void UnitSession::new_stream() {
  if (phase_.first_counter >= 0 && phase_.last_counter >= phase_.first_counter)
    phase_.earlier_streams_expected +=
        static_cast<std::uint64_t>(phase_.last_counter - phase_.first_counter + 1);
  phase_.first_counter = phase_.last_counter = -1;
}

std::vector<rins::LinkEvent> UnitSession::take_link_events() {
  std::vector<rins::LinkEvent> events(
      link_events_.begin() + static_cast<std::ptrdiff_t>(link_events_taken_), link_events_.end());
  link_events_taken_ = link_events_.size();
  return events;
}

rins::LinkStats UnitSession::phase_frame_stats() const {
  rins::LinkStats stats = parser_.stats();
  stats.nav -= phase_start_stats_.nav;
  stats.other -= phase_start_stats_.other;
  stats.crc_errors -= phase_start_stats_.crc_errors;
  stats.bytes_skipped -= phase_start_stats_.bytes_skipped;
  stats.counter_gaps -= phase_start_stats_.counter_gaps;
  stats.bytes -= phase_start_stats_.bytes;
  return stats;
}

// The link's counters since the capture opened, and its events in the capture's byte offsets.
rins::LinkReport UnitSession::phase_link_report(const rins::LinkReport& now) const {
  rins::LinkReport phase;
  for (const auto& [name, value] : now.counters) {
    std::uint64_t before = 0;
    for (const auto& [n, v] : phase_start_link_.counters)
      if (n == name) before = v;
    phase.counters.emplace_back(name, value - before);
  }
  // The link's events only grow: the phase's are those after the ones it had at the start.
  const std::uint64_t start = phase_start_stats_.bytes;
  for (std::size_t i = phase_start_link_.events.size(); i < now.events.size(); ++i) {
    const rins::LinkEvent& e = now.events[i];
    phase.events.push_back({e.byte_offset - std::min(e.byte_offset, start), e.kind, e.detail});
  }
  return phase;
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
      if (!std::exchange(link_saw_restart_, false))  // the Modbus link reports it itself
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
      if (phase_.first_counter < 0) {
        phase_.first_counter = latest_->counter;
        ++phase_.streams;
      }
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
  capture_ = std::make_unique<rins::CaptureWriter>(path, rig_.unit_link_description());
  capture_events_ = {};
  phase_ = {};
  phase_start_stats_ = parser_.stats();
  phase_start_link_ = rig_.unit_link_report();
  set_capture_report(phase_start_link_);
}

std::optional<std::filesystem::path> UnitSession::close_capture(const std::string& end_reason) {
  if (!capture_) return std::nullopt;
  capture_->set_stats(phase_frame_stats());
  set_capture_report(rig_.unit_link_report());
  std::unique_ptr<rins::CaptureWriter> capture = std::move(capture_);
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
