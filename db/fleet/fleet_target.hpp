#pragma once
// Which central PostgreSQL a command talks to, and how it is named in messages. The URL follows
// libpq's conventions (postgresql://USER@HOST:PORT/DB?options, or "host=... dbname=..."); the
// password comes from ~/.pgpass (PGPASSFILE) or PGPASSWORD, never from a station file. Messages,
// logs and the station database show display(), which drops any password.
#include <optional>
#include <string>

namespace hilt::fleet {

struct FleetTarget {
  std::string url;     // as given (may carry a password when it came from HILT_FLEET_URL)
  std::string source;  // "--fleet-url", "HILT_FLEET_URL" or "station file FILE"
  // postgresql://USER@HOST:PORT/DB, without password and options. Throws hilt::InputError naming
  // the source (not the URL's text) when libpq cannot parse it.
  std::string display() const;
};

inline constexpr const char* kFleetUrlEnv = "HILT_FLEET_URL";

// --fleet-url when given, else $HILT_FLEET_URL when set and not empty, else the station file's
// fleet url when it has one; nullopt when none is configured.
std::optional<FleetTarget> resolve_fleet_target(const std::optional<std::string>& flag,
                                                const std::string& station_url = {},
                                                const std::string& station_file = {});

// The target or an InputError saying how to name one.
FleetTarget require_fleet_target(const std::optional<std::string>& flag,
                                 const std::string& station_url = {},
                                 const std::string& station_file = {});

// `text` with any password of `target` (and any "user:secret@" part of a URL) masked, for a
// message that might quote what libpq echoed.
std::string without_password(const std::string& text, const FleetTarget& target);

}  // namespace hilt::fleet
