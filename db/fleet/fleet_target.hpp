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
  std::string source;  // where it was named: a flag, a variable, "station file FILE"
  // postgresql://USER@HOST:PORT/DB, without password and options. Throws hilt::InputError naming
  // the source (not the URL's text) when libpq cannot parse it.
  std::string display() const;
};

// The station file's fleet server, when it names one (the faces put a --fleet-url flag and
// $HILT_FLEET_URL before it).
std::optional<FleetTarget> station_fleet_target(const std::string& station_url,
                                                const std::string& station_file);

// `text` with any password of `target` (and any "user:secret@" part of a URL) masked, for a
// message that might quote what libpq echoed.
std::string without_password(const std::string& text, const FleetTarget& target);

}  // namespace hilt::fleet
