#pragma once
// A real temporary directory for database files, removed with everything in it at scope end.
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "db/results_store.hpp"

namespace hilt::db::testing {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "hilt-db-test-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path file(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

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
