#pragma once
// Database test support: the shared TempDir and a sample run.
#include <string>

#include "db/results_store.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::db::testing {

using hilt::testing::TempDir;

// A unit, station and procedure in the store, ready for begin_run.
inline RunStart sample_run_start(ResultsStore& store, const std::string& serial = "SN-0001") {
  RunStart start;
  start.unit = store.upsert_unit({serial, "RINS-2A"});
  start.station = store.upsert_station({"lab-1", "simulated rig", std::string(64, 'a')});
  start.procedure =
      store.upsert_procedure({"acceptance", "1.0", std::string(64, 'b'), "name: acceptance\n"});
  start.operator_name = "tester";
  start.software_version = "0.1.0";
  start.git_hash = "abcdef012345";
  return start;
}

}  // namespace hilt::db::testing
