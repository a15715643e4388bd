#include "procedures/unit_session.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "rins_io/codec.hpp"

namespace hilt::procedures {

UnitSession::UnitSession(Rig& rig, CommandOptions options) : rig_(rig), options_(options) {
  rig_.unit_stream().add_sink(*this);
  rig_.unit_stream().add_frames(*this);
  last_nav_clock_s_ = rig_.clock().now_s();
}

UnitSession::~UnitSession() {
  capture_.reset();
  rig_.unit_stream().remove_frames(*this);
  rig_.unit_stream().remove_sink(*this);
}

std::string UnitSession::unit_time_text() const {
  if (!latest_) return "before the first NAV frame";
  char text[96];
  std::snprintf(text, sizeof text, "at unit time %.3f s (counter %lld)", latest_->time_s,
                static_cast<long long>(latest_->counter));
  return text;
}

// The open capture phase has the event in its sidecar (the pump hands it to every consumer);
// here the run stops if it cost data or began the unit's world again.
void UnitSession::on_link_event(const rins_io::LinkEvent& event) {
  // A command and its reply are the run's own doing: in the sidecar, not among the run's messages.
  if (event.kind == rins_io::LinkEventKind::kCommand ||
      event.kind == rins_io::LinkEventKind::kCommandReply)
    return;
  events_.push_back(event);
  if (event.kind == rins_io::LinkEventKind::kLinkLost && capture_) {
    throw UnitLinkLost("unit link lost " + unit_time_text() + " (" + event.detail +
                       ") while capturing " + capture_->path().filename().string() +
                       ": the capture has lost data from there (it is kept up to that point)");
  }
  if (event.kind == rins_io::LinkEventKind::kUnitRestart) {
    throw UnitRestarted("the unit restarted: " + event.detail +
                        ": its navigation, compensation and scheme began again, so nothing "
                        "measured across the restart holds" +
                        (capture_
                             ? " (" + capture_->path().filename().string() + " is kept up to there)"
                             : std::string()));
  }
}

void UnitSession::on_frame(const rins_io::RawFrame& frame) {
  if (frame.id == static_cast<std::uint8_t>(rins_io::MessageId::kNav) &&
      frame.payload.size() == rins_io::kNavPayloadBytes) {
    const rins_io::NavFrame nav =
        rins_io::decode_nav(frame.payload.first<rins_io::kNavPayloadBytes>());
    latest_ = rins_io::to_sample(nav, unwrapper_.unwrap(nav.counter));
    last_nav_clock_s_ = rig_.clock().now_s();
    if (capture_) capture_->count_nav(latest_->counter);
    if (collecting_) collected_.push_back(*latest_);
  }
}

void UnitSession::command(const rins_io::Command& command, const std::function<void()>& poll) {
  const std::string name(rins_io::message_name(rins_io::message_id(command)));
  rins_io::UnitCommands& commands = rig_.unit_commands();
  for (int attempt = 1; attempt <= options_.tries; ++attempt) {
    commands.send(command);
    std::optional<rins_io::AckResult> reply;
    const bool replied = wait_until(
        rig_.clock(),
        [&] {
          if (poll) poll();
          reply = commands.reply();
          return reply.has_value();
        },
        options_.ack_timeout_s, 0.005);
    if (!replied) continue;
    if (*reply == rins_io::AckResult::kOk) return;
    throw hilt::Error("the unit refused " + name + ": " +
                      std::string(rins_io::ack_result_text(*reply)));
  }
  throw hilt::Error("no ACK from the unit to " + name + " after " + std::to_string(options_.tries) +
                    " tries of " + std::to_string(options_.ack_timeout_s).substr(0, 4) + " s");
}

void UnitSession::send_no_wait(const rins_io::Command& command) noexcept {
  try {
    rig_.unit_commands().send(command);
  } catch (...) {
  }
}

void UnitSession::open_capture(const std::filesystem::path& path) {
  if (capture_) close_capture();
  // What the link noticed since its last read (the reply to the last command is noted between
  // reads) belongs to the stream before the file: one read without waiting hands it on first.
  rig_.unit_stream().poll(std::chrono::milliseconds(0));
  capture_ = std::make_unique<CapturePhase>(path, rig_.unit_link_description(), rig_.unit_stream(),
                                            rig_.clock());
}

std::optional<ClosedCapture> UnitSession::close_capture(const std::string& end_reason) {
  if (!capture_) return std::nullopt;
  const std::unique_ptr<CapturePhase> capture = std::move(capture_);
  last_phase_ = capture->stats();
  ClosedCapture closed{capture->path(), capture->close(end_reason)};
  return closed;
}

std::filesystem::path UnitSession::sync_capture() {
  if (!capture_) throw hilt::Error("no capture is open");
  capture_->sync();
  return capture_->path();
}

std::vector<rins_io::NavSample> UnitSession::stop_collecting() {
  collecting_ = false;
  return std::move(collected_);
}

}  // namespace hilt::procedures
