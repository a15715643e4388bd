#pragma once
// The station lock on this host (docs/turntable.md, "One station, one master"): whatever moves a
// table or talks to a unit first takes an exclusive lock on each endpoint it drives, keyed by the
// endpoint itself (a TCP address or a serial device's real path), never by a station file's name,
// so two station files for one table are one station, and `hilt capture` on a link a station names
// conflicts with a run on that station. The locks are Linux open-file-description locks on small
// files in the lock directory: they die with the process that holds them (kill -9 included), so
// there is never a stale lock to clean by hand. Each file holds its holder's command, pid, user,
// start time and run id, which a refused taker and `hilt lock --status` print.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "harness/station/station.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::station {

// One thing a station drives: its key ("tcp:127.0.0.1:1502", "serial:/dev/pts/3") and what it is
// to the station ("turntable", "unit link"), for messages.
struct LockedResource {
  std::string key;
  std::string role;
  bool operator==(const LockedResource&) const = default;
};

// What a holder wrote into its lock file.
struct LockHolder {
  std::string key;
  std::string role;
  std::string command;  // the holder's command line
  long pid = 0;
  std::string user;
  std::string since;  // UTC, ISO 8601
  std::string run;    // the run's id once it has one, else empty
};

// A lock another process holds: exit 2 like every refusal of bad input.
class StationBusy : public InputError {
 public:
  using InputError::InputError;
};

// The directory set_lock_directory() named (hilt: $HILT_LOCK_DIR, read by the command line); else
// /run/lock/hilt where /run/lock is writable; else /tmp/hilt-locks. Created (mode 1777, so every
// user of the host shares it) when a lock is first taken.
std::filesystem::path lock_directory();
// For the whole process, before any lock is taken; empty: the default above.
void set_lock_directory(const std::filesystem::path& dir);

// The endpoints a station drives: its Modbus turntable's and its unit link's. None for the
// in-process simulated rig (it drives nothing outside the process).
std::vector<LockedResource> station_resources(const Station& station);
// The turntable's endpoint alone (`hilt turntable`); none for a simulated table.
std::vector<LockedResource> turntable_resources(const Station& station);
// A unit link's endpoint (`hilt capture`).
LockedResource link_resource(const rins_io::LinkSpec& spec, const std::string& what = "unit link");

class StationLock {
 public:
  // Takes every resource or none: throws StationBusy naming the first one held by someone else,
  // with its holder. `resources` may be empty (nothing to lock).
  static StationLock take(const std::vector<LockedResource>& resources);
  StationLock(StationLock&& other) noexcept;
  StationLock& operator=(StationLock&& other) noexcept;
  StationLock(const StationLock&) = delete;
  StationLock& operator=(const StationLock&) = delete;
  ~StationLock();  // releases

  // Records the run's id in every lock file (the holder knows it once the run is recorded).
  void set_run(std::int64_t run);
  bool empty() const noexcept { return held_.empty(); }

 private:
  struct Held {
    LockHolder holder;
    int fd = -1;
  };
  StationLock() = default;
  void release() noexcept;
  std::vector<Held> held_;
};

// Every lock held now in the lock directory (a file whose lock is free is not listed).
std::vector<LockHolder> lock_holders();

// "held by `hilt run ...` (pid 12, user ci, since ..., run 7)".
std::string describe_holder(const LockHolder& holder);

}  // namespace hilt::station
