#pragma once
// Station files (YAML): which turntable (simulated, Modbus TCP or RTU with its register map), the
// unit's link, the site, the station's motion limits and its id. Validated before anything moves,
// every problem at once with FILE:LINE:COL (by the reader of procedure files,
// procedures/yaml_reader/). The format is documented in docs/turntable.md; shipped examples are in
// stations/.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/mounting.hpp"
#include "core/site.hpp"
#include "turntable/acl_config.hpp"
#include "turntable/limits.hpp"
#include "turntable/modbus_config.hpp"
#include "turntable/register_map.hpp"

namespace hilt::station {

// The drivers a station file's turntable.type chooses (docs/turntable.md "Drivers"); `sim` is
// another name for `simulated`.
enum class TurntableKind { kSimulated, kModbusTcp, kModbusRtu, kAclTcp, kAclSerial };
// "simulated", "modbus_tcp", "modbus_rtu", "acl_tcp", "acl_serial"
const char* to_string(TurntableKind kind) noexcept;
bool is_acl(TurntableKind kind) noexcept;

struct StationTurntable {
  TurntableKind kind = TurntableKind::kSimulated;
  // Endpoint, unit id, response timeout, retries and register map (Modbus kinds only; the limits
  // inside are overwritten by Station::limits, see modbus_options()).
  turntable::ModbusOptions modbus;
  // ACL kinds only (the limits inside are Station::limits, see acl_options()).
  turntable::AclOptions acl;
};

// The grade of the units the station tests: the random walks `hilt plan` assumes (the ICD
// grade's, as the simulated unit has them, unless the station file says otherwise).
struct UnitGrade {
  double gyro_arw_dpsh = 0.0005;  // gyro angle random walk, deg/sqrt(h)
  double accel_vrw_ug_rhz = 5.0;  // accelerometer velocity random walk, ug/sqrt(Hz)
};

// The procedures an operator may choose on this station's panel (`hilt serve`): built-in names or
// procedure files; `default_name` is preselected and is one of `allowed`.
struct StationProcedures {
  std::vector<std::string> allowed = {"acceptance", "ci-acceptance", "characterisation"};
  std::string default_name = "acceptance";
};

// One place for a unit on the station's table: its name ("A", "B", ...), its link spec
// ("serial:/dev/ttyUSB0?baud=460800", "tcp:HOST:PORT", "modbus-tcp:...", or "sim") and mounting.
struct Socket {
  std::string name = "A";
  std::string link = "sim";
  Mounting mounting;
};

struct Station {
  std::string id = "sim";
  std::string description;
  StationTurntable turntable;
  // The unit's link spec: "serial:/dev/ttyUSB0?baud=460800", "tcp:HOST:PORT" or "sim" (socket
  // A's, on a station with several).
  std::string unit_link = "sim";
  // Every socket in order: `unit:` is socket A alone, `units:` a fixture's list.
  std::vector<Socket> sockets = {Socket{}};
  UnitGrade unit_grade;
  Site site;  // the file's site: latitude_deg, longitude_deg, height_m, table_zero_azimuth_deg
  turntable::StationLimits limits;
  StationProcedures procedures;
  // The fleet's central PostgreSQL (postgresql://USER@HOST:PORT/DB), empty: none. Never with a
  // password (it would be in the file's text and hash): libpq takes it from ~/.pgpass or
  // PGPASSWORD.
  std::string fleet_url;
  // Traceability: where it came from ("<built-in>" for the default), its exact text and sha256.
  std::string source;
  std::string text;
  std::string sha256;
};

// Reads and validates a station file. Throws hilt::InputFileError listing every problem, one
// "FILE:LINE:COL: message" a line (syntax, unknown or duplicate fields, missing or mistyped fields,
// out-of-range values, a bad unit link or register map); hilt::InputError naming the file when it
// cannot be read.
Station load_station(const std::filesystem::path& path);
// The same from text; `source_name` stands for the file name in messages.
Station parse_station(std::string_view text, std::string_view source_name);

// The built-in in-process simulated rig: simulated turntable and unit, TT-MB-1 limits tightened to
// what the procedures need, a mid-latitude site with the table zero at north.
Station default_sim_station();

// The Modbus options of a Modbus station, with the station's limits.
turntable::ModbusOptions modbus_options(const Station& station);
// The ACL options of an ACL station, with the station's limits.
turntable::AclOptions acl_options(const Station& station);

}  // namespace hilt::station
