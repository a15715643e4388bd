// hilt lock --status [--station FILE]: the station locks held on this host, with their holders
// (docs/turntable.md, "One station, one master"); with --station only those of that station's
// endpoints. Reads only: it takes no lock and frees none (a lock dies with its process).
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "harness/cli/command.hpp"
#include "harness/station/station.hpp"
#include "harness/station/station_lock.hpp"

namespace hilt::cli {
namespace {

struct LockOptions {
  bool status = false;
  std::string station_file;
};

int show_status(const LockOptions& o) {
  std::vector<station::LockHolder> holders = station::lock_holders();
  if (!o.station_file.empty()) {
    const std::vector<station::LockedResource> mine =
        station::station_resources(station::load_station(o.station_file));
    std::erase_if(holders, [&](const station::LockHolder& h) {
      return std::none_of(mine.begin(), mine.end(),
                          [&](const station::LockedResource& r) { return r.key == h.key; });
    });
  }
  if (holders.empty()) {
    std::cout << "no station lock held (lock directory " << station::lock_directory().string()
              << ")\n";
    return terminal::kExitOk;
  }
  for (const station::LockHolder& h : holders)
    std::cout << fmt::format("{} ({}): {}\n", h.key, h.role, station::describe_holder(h));
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<LockOptions>();
  sub.add_flag("--status", o->status, "list the station locks held on this host and their holders")
      ->required();
  sub.add_option("--station", o->station_file, "only the locks of this station file's endpoints")
      ->check(CLI::ExistingFile);
  return [o] { return show_status(*o); };
}

const RegisterCommand kRegister{
    {"lock", "the station locks held on this host (who drives which table and unit)", setup}};

}  // namespace
}  // namespace hilt::cli
