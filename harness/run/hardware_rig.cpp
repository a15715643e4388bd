#include "harness/run/hardware_rig.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "harness/run/station_turntable.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::harness::run {

namespace {
// Longest single read: short enough to poll abort flags and deadlines promptly.
constexpr double kMaxReadS = 0.02;
}  // namespace

struct HardwareRig::Impl final : Clock {
  Impl(std::unique_ptr<turntable::Turntable> t, std::unique_ptr<rins::Link> l)
      : table(std::move(t)), link(std::move(l)) {}

  double now_s() override { return steady.now_s(); }
  // Reads the unit's link until `seconds` have passed, delivering what arrives.
  void sleep_for(double seconds) override {
    const double deadline = steady.now_s() + std::max(seconds, 0.0);
    do {
      const double remaining = std::clamp(deadline - steady.now_s(), 0.001, kMaxReadS);
      const rins::ReadResult r = link->read_some(
          buffer, std::chrono::milliseconds(static_cast<long>(std::ceil(remaining * 1000))));
      if (r.size > 0 && sink) sink->on_bytes(std::span<const std::uint8_t>(buffer.data(), r.size));
      forward_link_events();
    } while (steady.now_s() < deadline);
  }

  // The link's new events (a line lost and back) to the sink, after the bytes before them.
  void forward_link_events() {
    const rins::LinkReport report = link->report();
    for (; events_seen < report.events.size(); ++events_seen)
      if (sink) sink->on_link_event(report.events[events_seen]);
  }

  SteadyClock steady;
  std::unique_ptr<turntable::Turntable> table;
  std::unique_ptr<rins::Link> link;
  rins::ByteSink* sink = nullptr;
  std::size_t events_seen = 0;
  std::array<std::uint8_t, 1 << 14> buffer{};
};

HardwareRig::HardwareRig(std::unique_ptr<turntable::Turntable> table,
                         std::unique_ptr<rins::Link> link)
    : impl_(std::make_unique<Impl>(std::move(table), std::move(link))) {}

std::unique_ptr<HardwareRig> HardwareRig::from_station(const Station& station) {
  if (station.turntable.kind == TurntableKind::kSimulated)
    throw hilt::InputError("station " + station.id +
                           ": a simulated turntable runs on the in-process rig only (unit link "
                           "'sim'); use a modbus_tcp or modbus_rtu turntable for real links");
  if (station.unit_link == "sim")
    throw hilt::InputError("station " + station.id +
                           ": unit link 'sim' needs the simulated turntable; give a serial: or "
                           "tcp: link for a Modbus turntable");
  auto link = rins::open_link(rins::parse_link_spec(station.unit_link));
  static SteadyClock unused;  // the Modbus backend keeps no clock
  return std::make_unique<HardwareRig>(make_turntable(station, unused), std::move(link));
}

HardwareRig::~HardwareRig() = default;

turntable::Turntable& HardwareRig::turntable() { return *impl_->table; }
Clock& HardwareRig::clock() { return *impl_; }
void HardwareRig::set_unit_sink(rins::ByteSink* sink) { impl_->sink = sink; }
void HardwareRig::send_to_unit(std::span<const std::uint8_t> frame) { impl_->link->write(frame); }
std::string HardwareRig::description() const {
  return "unit on " + impl_->link->description() + ", turntable " +
         impl_->table->identify().description;
}

}  // namespace hilt::harness::run
