// The measurement table against docs/procedures.md (the user's list of names for limits) and
// against the loader (a limit may name exactly the table's limitable entries).
#include "procedures/measurement_names.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

namespace hilt::procedures {
namespace {

struct DocRow {
  std::string unit;  // "bool" for booleans
};

// The rows of docs/procedures.md's "Measurements of `estimate` and `verify`" table, by name, and
// the names in its "Measurements of `attitude`" line (unit "deg").
std::map<std::string, DocRow> documented_measurements() {
  std::ifstream file(std::string(HILT_SOURCE_DIR) + "/docs/procedures.md");
  EXPECT_TRUE(file) << "docs/procedures.md";
  std::map<std::string, DocRow> rows;
  const std::regex name_re("`([a-z0-9_]+)`");
  bool in_table = false;
  std::string line;
  while (std::getline(file, line)) {
    if (line.rfind("Measurements of `estimate` and `verify`", 0) == 0) in_table = true;
    if (in_table && line.rfind("| `", 0) == 0) {
      std::istringstream cells(line.substr(1));
      std::string names, unit;
      std::getline(cells, names, '|');
      std::getline(cells, unit, '|');
      unit.erase(0, unit.find_first_not_of(' '));
      unit.erase(unit.find_last_not_of(' ') + 1);
      for (std::sregex_iterator it(names.begin(), names.end(), name_re), end; it != end; ++it)
        rows[(*it)[1]] = {unit};
    }
    if (line.rfind("Measurements of `attitude`:", 0) == 0) {
      const std::string list = line.substr(line.find(':'));
      for (std::sregex_iterator it(list.begin(), list.end(), name_re), end; it != end; ++it)
        rows[(*it)[1]] = {"deg"};
      in_table = false;
    }
  }
  return rows;
}

TEST(MeasurementNames, DocsListEveryLimitableNameWithItsUnit) {
  const std::map<std::string, DocRow> documented = documented_measurements();
  std::set<std::string> in_table;
  for (const MeasurementInfo& info : limitable_measurements()) {
    in_table.insert(std::string(info.name));
    const auto row = documented.find(std::string(info.name));
    ASSERT_NE(row, documented.end()) << info.name << " is not in docs/procedures.md";
    EXPECT_EQ(row->second.unit, info.is_bool ? "bool" : std::string(info.unit)) << info.name;
  }
  for (const auto& [name, row] : documented)
    EXPECT_TRUE(in_table.count(name)) << name << " is documented but not in the table";
}

TEST(MeasurementNames, OnlyLimitableEntriesAreFound) {
  EXPECT_EQ(find_limitable_measurement("dt_ge_s")->unit, "s");
  EXPECT_TRUE(find_limitable_measurement("linear")->is_bool);
  EXPECT_EQ(find_limitable_measurement("encoder_delay_s"), nullptr);  // compensate step data
  EXPECT_EQ(find_limitable_measurement("dt_gee_s"), nullptr);
  std::set<std::string_view> names;
  for (const MeasurementInfo& info : limitable_measurements()) names.insert(info.name);
  EXPECT_EQ(names.size(), limitable_measurements().size()) << "a name is listed twice";
}

TEST(MeasurementNames, StairNamesCarryTheNominalRate) {
  EXPECT_EQ(stair_at_rate_name(5.99957), "stair_deg_at_6_dps");
  EXPECT_EQ(stair_at_rate_name(1.0), "stair_deg_at_1_dps");
  EXPECT_EQ(stair_at_rate_name(12.0004), "stair_deg_at_12_dps");
  EXPECT_EQ(stair_at_rate_name(0.5), "stair_deg_at_0.5_dps");
}

}  // namespace
}  // namespace hilt::procedures
