#include "harness/run/batch_rigs.hpp"

#include <algorithm>
#include <set>

#include "core/error.hpp"
#include "harness/run/hardware_rig.hpp"
#include "harness/run/sim_rig.hpp"
#include "harness/run/station_turntable.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::run {

namespace {

constexpr int kMaxSimUnits = 16;

std::string socket_list(const station::Station& station) {
  std::string names;
  for (const station::Socket& s : station.sockets) names += (names.empty() ? "" : ", ") + s.name;
  return names;
}

// Every socket's unit on the simulated rig: its own options or the request's with seed
// sim.seed + index; its mounting's yaw as where it really stands on the table.
std::vector<sim::SimOptions> sim_units(const RunRequest& request, const station::Station& station) {
  const std::size_t n = station.sockets.size();
  if (!request.sim_sockets.empty() && request.sim_sockets.size() != n)
    throw InputError("the --sim-... options give " + std::to_string(request.sim_sockets.size()) +
                     " values for the " + std::to_string(n) + " sockets of station " + station.id +
                     ": give one value (every unit) or one per socket");
  std::vector<sim::SimOptions> units;
  for (std::size_t k = 0; k < n; ++k) {
    const station::Socket& socket = station.sockets[k];
    sim::SimOptions sim = request.sim_sockets.empty() ? request.sim : request.sim_sockets[k];
    if (request.sim_sockets.empty()) sim.seed += k;
    sim.site = station.site;
    if (socket.mounting.pitch_deg != 0 || socket.mounting.roll_deg != 0)
      throw InputError("socket " + socket.name +
                       ": the simulated rig mounts units in yaw only (mounting pitch_deg and "
                       "roll_deg must be 0)");
    sim.table_zero_error_deg += socket.mounting.yaw_deg;
    units.push_back(sim);
  }
  return units;
}

// The serial numbers in socket order ("-": empty), checked against the station's sockets; a
// simulated unit's default is SIM-<its seed>.
std::vector<std::string> serials(const RunRequest& request, const station::Station& station,
                                 const std::vector<sim::SimOptions>& simulated) {
  std::vector<std::string> given = request.unit_serials;
  if (given.empty() && request.unit_serial && !request.unit_serial->empty())
    given = {*request.unit_serial};
  const std::size_t n = station.sockets.size();
  if (given.empty()) {
    if (!is_simulated(station) && n > 1)
      throw InputError("station " + station.id + " has " + std::to_string(n) + " sockets (" +
                       socket_list(station) +
                       "): give one --unit per socket, in that order ('-' for an empty one)");
    for (std::size_t k = 0; k < n; ++k)
      given.push_back(is_simulated(station) ? "SIM-" + std::to_string(simulated[k].seed)
                                            : "UNKNOWN");
  }
  if (given.size() != n)
    throw InputError(std::to_string(given.size()) + " unit serial number" +
                     (given.size() == 1 ? "" : "s") + " for the " + std::to_string(n) +
                     " sockets of station " + station.id + " (" + socket_list(station) +
                     "): give one --unit per socket, in that order ('-' for an empty one)");
  std::set<std::string> seen;
  for (const std::string& serial : given) {
    if (serial.empty())
      throw InputError("an empty unit serial number (use '-' for an empty socket)");
    if (serial != "-" && !seen.insert(serial).second)
      throw InputError("unit " + serial + " is given for two sockets");
  }
  if (seen.empty()) throw InputError("every socket is empty ('-'): nothing to test");
  return given;
}

std::unique_ptr<procedures::Rig> open_socket_rig(const station::Station& station,
                                                 const station::Socket& socket,
                                                 std::unique_ptr<turntable::Turntable> table) {
  try {
    return std::make_unique<HardwareRig>(std::move(table),
                                         rins_io::open_link(rins_io::parse_link_spec(socket.link)));
  } catch (const InputError& e) {
    throw InputError("socket " + socket.name + " of station " + station.id + ": " + e.what());
  } catch (const Error& e) {
    throw Error("socket " + socket.name + " of station " + station.id + ": " + e.what());
  }
}

}  // namespace

bool is_simulated(const station::Station& station) {
  return station.turntable.kind == station::TurntableKind::kSimulated || station.unit_link == "sim";
}

station::Station request_station(const RunRequest& request) {
  station::Station station = request.station_file ? station::load_station(*request.station_file)
                                                  : station::default_sim_station();
  if (request.sim_units == 0) return station;
  if (!is_simulated(station))
    throw InputError("--sim-units runs on the in-process simulated rig: station " + station.id +
                     " has real links (its sockets are its units:)");
  if (request.sim_units < 1 || request.sim_units > kMaxSimUnits)
    throw InputError("--sim-units " + std::to_string(request.sim_units) + ": 1 to " +
                     std::to_string(kMaxSimUnits) + " units");
  const auto n = static_cast<std::size_t>(request.sim_units);
  if (station.sockets.size() > 1 && station.sockets.size() != n)
    throw InputError("--sim-units " + std::to_string(n) + " for station " + station.id +
                     ", which has " + std::to_string(station.sockets.size()) + " sockets");
  if (station.sockets.size() == 1) {
    station.sockets.clear();
    for (std::size_t k = 0; k < n; ++k)
      station.sockets.push_back({std::string(1, static_cast<char>('A' + k)), "sim", {}});
  }
  return station;
}

BatchRigs make_rigs(const RunRequest& request, const station::Station& station) {
  const std::size_t n = station.sockets.size();
  const std::vector<sim::SimOptions> simulated =
      is_simulated(station) ? sim_units(request, station) : std::vector<sim::SimOptions>{};
  const std::vector<std::string> units = serials(request, station, simulated);
  BatchRigs rigs;
  if (is_simulated(station)) {
    for (std::size_t k = 0; k < n; ++k) {
      if (units[k] == "-") continue;
      rigs.sockets.push_back(
          {station.sockets[k], units[k],
           std::make_unique<SimRig>(simulated[k], station.limits, request.sim_time_scale)});
    }
    return rigs;
  }
  if (station.turntable.kind == station::TurntableKind::kSimulated)
    throw InputError("station " + station.id +
                     ": a simulated turntable runs on the in-process rig only (unit link "
                     "'sim'); use a Modbus or ACL turntable for real links");
  static SteadyClock unused;  // the real backends keep no clock
  std::unique_ptr<turntable::Turntable> table = make_turntable(station, unused);
  const auto occupied =
      static_cast<int>(std::ranges::count_if(units, [](const std::string& u) { return u != "-"; }));
  if (occupied > 1) rigs.table = std::make_unique<SharedTurntable>(std::move(table), occupied);
  for (std::size_t k = 0; k < n; ++k) {
    if (units[k] == "-") continue;
    const int index = static_cast<int>(rigs.sockets.size());
    rigs.sockets.push_back(
        {station.sockets[k], units[k],
         open_socket_rig(station, station.sockets[k],
                         rigs.table ? rigs.table->for_run(index) : std::move(table))});
  }
  return rigs;
}

}  // namespace hilt::run
