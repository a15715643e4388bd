#pragma once
// A station's database in a temporary directory with finished runs in it, as `hilt run` leaves
// them (two steps, dt_ge_s measured in both, a capture artifact), and what the tests compare: the
// content of its run tables, and the central server's view of it.
#include <chrono>
#include <string>

#include "db/fleet/pg.hpp"
#include "db/results_store.hpp"
#include "db/sqlite.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::fleet::testing {

// UTC text of a time point, as the station's database stores it.
std::string utc_text(std::chrono::system_clock::time_point t);

struct RunSpec {
  std::string serial = "SN-1";
  std::string model = "RINS-2A";
  int extra_measurements = 3;  // besides dt_ge_s (twice) and dt_ga_s
  double dt_ge_s = 3.5e-4;
  // The estimate's dt_ge_s limit gets the marginal band +-this (judged with it) when set.
  std::optional<double> dt_ge_marginal_s{};
  RunStatus status = RunStatus::kPassed;
  std::string start_utc{};  // empty: now
  std::string station = "lab-1";
  std::string batch_uuid{};  // a unit of a batch: its batch and socket
  std::string socket{};
};

class LocalStation {
 public:
  LocalStation();
  db::ResultsStore& store() { return store_; }
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& dir() const { return dir_.path(); }

  db::RunId add_run(const RunSpec& spec = {});
  // Measurements in the station's database (all runs).
  std::int64_t count(const std::string& sql);
  // Every row of runs, steps, measurements and artifacts as text: equal before and after means
  // nothing in them changed (acknowledgements included).
  std::string snapshot();
  // Forgets every acknowledgement (as if the server's commits had never been recorded here).
  void forget_acknowledgements();

 private:
  hilt::testing::TempDir dir_{"hilt-station"};
  std::filesystem::path path_ = dir_.file("hilt.db");
  db::ResultsStore store_;
};

// A connection to the test server's `database` as role hilt.
pg::Connection connect(const std::string& database);
// One number from the server: SELECT ... on `database`.
std::int64_t central_count(const std::string& database, const std::string& sql);

}  // namespace hilt::fleet::testing
