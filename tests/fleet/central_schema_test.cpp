// The central schema: created by the first sync, versioned, never touched when newer.
#include "db/fleet/central_schema.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

#include "tests/fleet/fleet_server.hpp"
#include "tests/fleet/local_station.hpp"

namespace hilt::fleet {
namespace {

using testing::central_count;
using testing::connect;
using ::testing::HasSubstr;

class CentralSchema : public ::testing::Test {
 protected:
  void SetUp() override {
    HILT_NEED_POSTGRES();
    database_ = testing::fresh_database();
  }
  std::string database_;
};

TEST_F(CentralSchema, AnEmptyDatabaseGetsEveryTableAndIndexOnce) {
  pg::Connection c = connect(database_);
  EXPECT_EQ(read_central_version(c), 0);
  ensure_central_schema(c, SchemaUse::write);
  EXPECT_EQ(read_central_version(c), central_schema_version());
  ensure_central_schema(c, SchemaUse::write);  // a second time: nothing to do
  EXPECT_EQ(central_count(database_, "SELECT count(*) FROM hilt.schema_version"),
            central_schema_version());
  EXPECT_EQ(central_count(database_,
                          "SELECT count(*) FROM pg_tables WHERE schemaname = 'hilt' AND tablename "
                          "IN ('schema_version', 'stations', 'procedures', 'runs', 'steps', "
                          "'measurements', 'artifacts')"),
            7);
  // The indexes the fleet's queries use.
  EXPECT_EQ(central_count(database_,
                          "SELECT count(*) FROM pg_indexes WHERE schemaname = 'hilt' AND indexname "
                          "IN ('runs_by_start', 'runs_by_unit', 'runs_by_station', "
                          "'runs_by_station_name', 'runs_by_model', 'measurements_trend')"),
            6);
  EXPECT_THAT(c.exec("SELECT applied_by FROM hilt.schema_version").get_text(0, 0),
              HasSubstr("hilt "));
}

TEST_F(CentralSchema, TwoStationsCreatingItAtOnceCreateItOnce) {
  std::string errors[2];
  std::thread first([&] {
    try {
      pg::Connection c = connect(database_);
      ensure_central_schema(c, SchemaUse::write);
    } catch (const std::exception& e) {
      errors[0] = e.what();
    }
  });
  std::thread second([&] {
    try {
      pg::Connection c = connect(database_);
      ensure_central_schema(c, SchemaUse::write);
    } catch (const std::exception& e) {
      errors[1] = e.what();
    }
  });
  first.join();
  second.join();
  EXPECT_EQ(errors[0], "");
  EXPECT_EQ(errors[1], "");
  EXPECT_EQ(central_count(database_, "SELECT count(*) FROM hilt.schema_version"),
            central_schema_version());
}

TEST_F(CentralSchema, ReadersNeedTheSchemaAndNoneAcceptsANewerOne) {
  pg::Connection c = connect(database_);
  try {
    ensure_central_schema(c, SchemaUse::read);
    FAIL() << "an empty server has no results to read";
  } catch (const FleetError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no hilt results there yet"));
  }
  EXPECT_EQ(read_central_version(c), 0);  // a reader created nothing
  ensure_central_schema(c, SchemaUse::write);
  ensure_central_schema(c, SchemaUse::read);
  c.exec("INSERT INTO hilt.schema_version (version) VALUES (" +
         std::to_string(central_schema_version() + 1) + ")");
  for (const SchemaUse use : {SchemaUse::read, SchemaUse::write}) {
    try {
      ensure_central_schema(c, use);
      FAIL() << "a newer schema must be refused";
    } catch (const FleetError& e) {
      EXPECT_THAT(e.what(), HasSubstr("is newer than this hilt knows"));
      EXPECT_THAT(e.what(), HasSubstr(database_));
    }
  }
}

}  // namespace
}  // namespace hilt::fleet
