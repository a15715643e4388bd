#include "harness/run/hardware_rig.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hilt::run {

namespace {
// Longest single read: short enough to poll abort flags and deadlines promptly.
constexpr double kMaxReadS = 0.02;
}  // namespace

struct HardwareRig::Impl final : Clock {
  Impl(std::unique_ptr<turntable::Turntable> t, std::unique_ptr<rins_io::Link> l)
      : table(std::move(t)),
        link(std::move(l)),
        pump(link.get()),
        serial([this](std::span<const std::uint8_t> frame) { link->write(frame); }) {
    if (link->command_channel() == nullptr) pump.add_frames(serial);
  }

  double now_s() override { return steady.now_s(); }
  // Pumps the unit's link until `seconds` have passed.
  void sleep_for(double seconds) override {
    const double deadline = steady.now_s() + std::max(seconds, 0.0);
    do {
      const double remaining = std::clamp(deadline - steady.now_s(), 0.001, kMaxReadS);
      pump.poll(std::chrono::milliseconds(static_cast<long>(std::ceil(remaining * 1000))));
    } while (steady.now_s() < deadline);
  }

  SteadyClock steady;
  std::unique_ptr<turntable::Turntable> table;
  std::unique_ptr<rins_io::Link> link;
  rins_io::LinkPump pump;
  rins_io::SerialCommands serial;  // unless the link has a command channel of its own
};

HardwareRig::HardwareRig(std::unique_ptr<turntable::Turntable> table,
                         std::unique_ptr<rins_io::Link> link)
    : impl_(std::make_unique<Impl>(std::move(table), std::move(link))) {}

HardwareRig::~HardwareRig() = default;

turntable::Turntable& HardwareRig::turntable() { return *impl_->table; }
Clock& HardwareRig::clock() { return *impl_; }
rins_io::LinkPump& HardwareRig::unit_stream() { return impl_->pump; }
rins_io::UnitCommands& HardwareRig::unit_commands() {
  rins_io::UnitCommands* own = impl_->link->command_channel();
  return own != nullptr ? *own : impl_->serial;
}
std::string HardwareRig::unit_link_description() const { return impl_->link->description(); }
std::string HardwareRig::description() const {
  return "unit on " + impl_->link->description() + ", turntable " +
         impl_->table->identify().description;
}

}  // namespace hilt::run
