#include "rins_io/link_pump.hpp"

#include <algorithm>
#include <exception>

#include "rins_io/byte_order.hpp"

namespace hilt::rins_io {

LinkPump::LinkPump(Link* link) : link_(link), parser_(*this), buffer_(1 << 14) {}

LinkPump::LinkPump(Link& link, FrameHandler& frames, ByteSink* raw) : LinkPump(&link) {
  add_frames(frames);
  if (raw != nullptr) add_sink(*raw);
}

void LinkPump::add_sink(ByteSink& sink) { sinks_.push_back(&sink); }
void LinkPump::remove_sink(ByteSink& sink) noexcept { std::erase(sinks_, &sink); }
void LinkPump::add_frames(FrameHandler& frames) { frames_.push_back(&frames); }
void LinkPump::remove_frames(FrameHandler& frames) noexcept { std::erase(frames_, &frames); }

LinkCounters LinkPump::link_counters() const {
  return link_ != nullptr ? link_->counters() : LinkCounters{};
}

std::size_t LinkPump::poll(std::chrono::milliseconds timeout) {
  if (link_ == nullptr) return 0;
  const ReadResult r = link_->read_some(buffer_, timeout);
  deliver(std::span<const std::uint8_t>(buffer_.data(), r.size), r.received_at,
          link_->take_events());
  return r.size;
}

void LinkPump::deliver(std::span<const std::uint8_t> bytes, SteadyTime at,
                       std::vector<LinkEvent> events) {
  if (!bytes.empty()) received_at_ = at;
  pending_.insert(pending_.end(), std::make_move_iterator(events.begin()),
                  std::make_move_iterator(events.end()));
  // The link's events cut the bytes into pieces: each event goes on between the bytes before its
  // offset and those after it (one beyond these bytes waits for the bytes that reach it).
  const std::uint64_t start = offset_, end = start + bytes.size();
  std::size_t done = 0;
  while (!pending_.empty() && pending_.front().byte_offset <= end) {
    const LinkEvent event = std::move(pending_.front());
    pending_.pop_front();
    const std::size_t cut =
        static_cast<std::size_t>(std::max(event.byte_offset, start + done) - start);
    piece(bytes.subspan(done, cut - done));
    done = cut;
    if (event.kind == LinkEventKind::kUnitRestart) restarts_.on_link_restart();
    emit(event);
  }
  piece(bytes.subspan(done));
}

template <class Call>
void LinkPump::to_sinks(Call call) {
  std::exception_ptr first;
  for (ByteSink* sink : sinks_) {
    try {
      call(*sink);
    } catch (...) {
      if (!first) first = std::current_exception();
    }
  }
  if (first) std::rethrow_exception(first);
}

void LinkPump::piece(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return;
  piece_start_ = offset_;
  offset_ += bytes.size();
  std::exception_ptr failed;
  try {
    to_sinks([&](ByteSink& s) { s.on_bytes(bytes); });
  } catch (...) {
    failed = std::current_exception();
  }
  parser_.feed(bytes);
  if (decided_) emit(*std::exchange(decided_, std::nullopt));
  if (failed) std::rethrow_exception(failed);
}

void LinkPump::emit(const LinkEvent& event) {
  to_sinks([&](ByteSink& s) { s.on_link_event(event); });
}

void LinkPump::on_frame(const RawFrame& frame) {
  if (frame.id == static_cast<std::uint8_t>(MessageId::kNav) &&
      frame.payload.size() == kNavPayloadBytes &&
      restarts_.on_counter(get_le<std::uint32_t>(frame.payload.data())) == CounterStep::kRestart &&
      !decided_)
    decided_ =
        LinkEvent{piece_start_, LinkEventKind::kUnitRestart, restarts_.describe_counter_restart()};
  for (FrameHandler* f : frames_) f->on_frame(frame);
}

}  // namespace hilt::rins_io
