#include "harness/cli/terminal/defaults.hpp"

#include <cstdlib>

#include "core/error.hpp"

namespace hilt::terminal {

namespace {
std::optional<std::string> environment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  return std::string(value);
}
}  // namespace

std::filesystem::path resolve_database_path(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  return environment(kDbEnv).value_or("hilt.db");
}

std::optional<fleet::FleetTarget> resolve_fleet_target(const std::optional<std::string>& flag,
                                                       const std::string& station_url,
                                                       const std::string& station_file) {
  if (flag && !flag->empty()) return fleet::FleetTarget{*flag, "--fleet-url"};
  if (auto env = environment(kFleetUrlEnv)) return fleet::FleetTarget{*env, kFleetUrlEnv};
  return fleet::station_fleet_target(station_url, station_file);
}

fleet::FleetTarget require_fleet_target(const std::optional<std::string>& flag,
                                        const std::string& station_url,
                                        const std::string& station_file) {
  if (auto target = resolve_fleet_target(flag, station_url, station_file)) return *target;
  throw InputError(
      "no fleet server named: give --fleet-url URL, set HILT_FLEET_URL, or name one in the "
      "station file (fleet: {url: postgresql://USER@HOST/DATABASE}) and pass --station FILE");
}

std::string resolve_operator(const std::optional<std::string>& flag) {
  if (flag && !flag->empty()) return *flag;
  return environment("USER").value_or("unknown");
}

}  // namespace hilt::terminal
