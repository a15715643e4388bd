// Reading the central server: the fleet's history with its filters and the fleet's trend, against
// the same runs read from the stations' own databases.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "db/fleet/fleet_queries.hpp"
#include "db/fleet/sync.hpp"
#include "tests/fleet/fleet_server.hpp"
#include "tests/fleet/local_station.hpp"

namespace hilt::fleet {
namespace {

using ::testing::ElementsAre;
using testing::LocalStation;
using testing::server;

class FleetQueries : public ::testing::Test {
 protected:
  void SetUp() override {
    HILT_NEED_POSTGRES();
    database_ = testing::fresh_database();
    target_ = {server()->url(database_), "test"};
    // Station lab-1: three units of model A on 1, 2 and 3 March; lab-2: two of model B on 2 and
    // 4 March, the last one failed.
    a_.add_run({.serial = "A1", .model = "A", .dt_ge_s = 1e-4, .start_utc = day(1)});
    a_.add_run({.serial = "A2", .model = "A", .dt_ge_s = 2e-4, .start_utc = day(2, 10)});
    a_.add_run({.serial = "A3", .model = "A", .dt_ge_s = 3e-4, .start_utc = day(3)});
    b_.add_run(
        {.serial = "B1", .model = "B", .dt_ge_s = 4e-4, .start_utc = day(2), .station = "lab-2"});
    b_.add_run({.serial = "B2",
                .model = "B",
                .dt_ge_s = 5e-4,
                .status = RunStatus::kFailed,
                .start_utc = day(4),
                .station = "lab-2"});
    sync(a_.store(), target_);
    sync(b_.store(), target_);
  }
  static std::string day(int d, int hour = 8) {
    char text[32];
    std::snprintf(text, sizeof text, "2026-03-%02dT%02d:00:00.000Z", d, hour);
    return text;
  }
  std::vector<std::string> serials(const FleetHistoryFilter& filter) {
    pg::Connection c(target_);
    std::vector<std::string> out;
    for (const FleetRunSummary& r : fleet_history(c, filter)) out.push_back(r.summary.unit_serial);
    return out;
  }

  std::string database_;
  FleetTarget target_;
  LocalStation a_, b_;
};

TEST_F(FleetQueries, HistoryIsNewestFirstOverEveryStationWithItsFields) {
  EXPECT_THAT(serials({}), ElementsAre("B2", "A3", "A2", "B1", "A1"));
  pg::Connection c(target_);
  const std::vector<FleetRunSummary> runs = fleet_history(c, {});
  ASSERT_EQ(runs.size(), 5u);
  const FleetRunSummary& b2 = runs[0];
  const db::RunRecord local = b_.store().run(2);
  EXPECT_EQ(b2.uuid, local.uuid);
  EXPECT_EQ(b2.station_uuid, b_.store().station_uuid());
  EXPECT_EQ(b2.summary.id, 2);  // its number on its station
  EXPECT_EQ(b2.summary.station_name, "lab-2");
  EXPECT_EQ(b2.summary.start_utc, local.summary.start_utc);
  EXPECT_EQ(b2.summary.end_utc, local.summary.end_utc);
  EXPECT_EQ(b2.summary.status, RunStatus::kFailed);
  EXPECT_EQ(b2.summary.procedure_name, "acceptance");
  EXPECT_EQ(b2.summary.operator_name, "tester");
  EXPECT_EQ(b2.summary.pass_count, local.summary.pass_count);
  EXPECT_EQ(b2.summary.fail_count, local.summary.fail_count);
  EXPECT_EQ(b2.summary.none_count, local.summary.none_count);
  EXPECT_EQ(b2.start_at, local.summary.start_utc);  // a right clock: no offset applied
  EXPECT_DOUBLE_EQ(b2.clock_offset_s, 0.0);
  EXPECT_FALSE(b2.received_at.empty());
}

TEST_F(FleetQueries, HistoryFiltersByStationUnitStatusSinceAndLimit) {
  EXPECT_THAT(serials({.station = "lab-2"}), ElementsAre("B2", "B1"));
  EXPECT_THAT(serials({.station = a_.store().station_uuid()}), ElementsAre("A3", "A2", "A1"));
  EXPECT_THAT(serials({.unit_serial = "A2"}), ElementsAre("A2"));
  EXPECT_THAT(serials({.status = RunStatus::kFailed}), ElementsAre("B2"));
  EXPECT_THAT(serials({.since_utc = "2026-03-02T09:00:00Z"}), ElementsAre("B2", "A3", "A2"));
  EXPECT_THAT(serials({.limit = 2}), ElementsAre("B2", "A3"));
  EXPECT_THAT(serials({.station = "lab-9"}), ElementsAre());
}

TEST_F(FleetQueries, TrendIsTheMeasurementOverUnitsInTimeOrderLikeTheLocalOne) {
  pg::Connection c(target_);
  db::TrendFilter filter{.measurement = "dt_ge_s", .step = "estimate asynchronies"};
  const std::vector<db::TrendPoint> points = fleet_trend_points(c, filter);
  ASSERT_EQ(points.size(), 5u);
  std::vector<std::string> order;
  for (const db::TrendPoint& p : points) order.push_back(p.unit_serial);
  EXPECT_THAT(order, ElementsAre("A1", "B1", "A2", "A3", "B2"));
  EXPECT_DOUBLE_EQ(points[0].value, 1e-4);
  EXPECT_DOUBLE_EQ(points[4].value, 5e-4);
  EXPECT_EQ(points[4].station, "lab-2");
  EXPECT_EQ(points[4].unit_model, "B");
  EXPECT_EQ(points[4].unit, "s");
  EXPECT_EQ(points[4].low, -2e-3);
  EXPECT_EQ(points[4].high, 2e-3);
  EXPECT_EQ(points[4].verdict, Verdict::kPass);
  EXPECT_EQ(points[0].run, a_.store().run(1).uuid);

  // The same chart from the fleet as from one station's own database, for that station's runs.
  db::TrendFilter lab1 = filter;
  lab1.station = "lab-1";
  const db::Trend central = db::make_trend(fleet_trend_points(c, lab1), lab1, "fleet");
  const db::Trend local = db::make_trend(a_.store().trend_points(filter), filter, "local");
  ASSERT_EQ(central.points.size(), 3u);
  ASSERT_EQ(local.points.size(), 3u);
  EXPECT_DOUBLE_EQ(central.mean, local.mean);
  EXPECT_DOUBLE_EQ(central.sigma, local.sigma);
  EXPECT_NEAR(central.mean, 2e-4, 1e-15);
  // Moving ranges 1e-4 and 1e-4: sigma = 1e-4 / 1.128.
  EXPECT_NEAR(central.sigma, 1e-4 / db::kMovingRangeD2, 1e-15);

  // Filters: model, since.
  db::TrendFilter model_b = filter;
  model_b.unit_model = "B";
  EXPECT_EQ(fleet_trend_points(c, model_b).size(), 2u);
  db::TrendFilter since = filter;
  since.since_utc = "2026-03-03T00:00:00.000Z";
  EXPECT_EQ(fleet_trend_points(c, since).size(), 2u);
  // Both steps without a step: the chart asks which.
  db::TrendFilter both{.measurement = "dt_ge_s"};
  EXPECT_EQ(fleet_trend_points(c, both).size(), 10u);
  EXPECT_THROW(db::make_trend(fleet_trend_points(c, both), both, "fleet"), InputError);
  EXPECT_THAT(fleet_measurement_names(c),
              ElementsAre("dt_ga_s", "dt_ge_s", "linear", "stair_0", "stair_1", "stair_2"));
}

}  // namespace
}  // namespace hilt::fleet
