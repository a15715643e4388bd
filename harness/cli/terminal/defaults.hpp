#pragma once
// The defaults a user's command line falls back on, read here and nowhere below the faces: the
// results database ($HILT_DB), the fleet server ($HILT_FLEET_URL, then the station file's) and the
// operator ($USER). The libraries take the resolved values.
#include <filesystem>
#include <optional>
#include <string>

#include "db/fleet/fleet_target.hpp"

namespace hilt::terminal {

inline constexpr const char* kDbEnv = "HILT_DB";
inline constexpr const char* kFleetUrlEnv = "HILT_FLEET_URL";
inline constexpr const char* kDbOptionHelp =
    "results database (default: $HILT_DB when set, else ./hilt.db)";

// --db FILE when given, else $HILT_DB when set and non-empty, else ./hilt.db.
std::filesystem::path resolve_database_path(const std::optional<std::string>& flag);

// --fleet-url when given, else $HILT_FLEET_URL when set and not empty, else the station file's
// fleet url when it has one; nullopt when none is configured.
std::optional<fleet::FleetTarget> resolve_fleet_target(const std::optional<std::string>& flag,
                                                       const std::string& station_url = {},
                                                       const std::string& station_file = {});

// The target or an InputError saying how to name one.
fleet::FleetTarget require_fleet_target(const std::optional<std::string>& flag,
                                        const std::string& station_url = {},
                                        const std::string& station_file = {});

// --operator when given, else $USER, else "unknown".
std::string resolve_operator(const std::optional<std::string>& flag);

}  // namespace hilt::terminal
