// Which server a command uses and how it is named: never with a password.
#include "db/fleet/fleet_target.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"

namespace hilt::fleet {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(FleetTarget, TheStationFilesServerNamesTheFile) {
  const auto station = station_fleet_target("postgresql://st@h/db", "s.yaml");
  ASSERT_TRUE(station.has_value());
  EXPECT_EQ(station->url, "postgresql://st@h/db");
  EXPECT_EQ(station->source, "station file s.yaml");
  EXPECT_FALSE(station_fleet_target("", "s.yaml").has_value());
}

TEST(FleetTarget, DisplayDropsThePasswordInEveryForm) {
  const char* secret = "s3cr3t-Pa55";
  for (const std::string& url :
       {std::string("postgresql://hilt:") + secret + "@db.example:5433/results?sslmode=require",
        std::string("host=db.example port=5433 dbname=results user=hilt password=") + secret,
        std::string("postgresql://hilt@db.example:5433/results?password=") + secret}) {
    const FleetTarget target{url, "HILT_FLEET_URL"};
    EXPECT_EQ(target.display(), "postgresql://hilt@db.example:5433/results") << url;
    EXPECT_THAT(without_password("could not connect with " + url, target), Not(HasSubstr(secret)))
        << url;
  }
}

TEST(FleetTarget, UnparseableUrlIsAnInputErrorThatDoesNotRepeatIt) {
  const FleetTarget target{"postgresql://hilt:pw-in-bad-url@host/db?colour=blue", "--fleet-url"};
  try {
    (void)target.display();
    FAIL() << "an unknown option must not parse";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--fleet-url"));
    EXPECT_THAT(e.what(), Not(HasSubstr("pw-in-bad-url")));
  }
}

}  // namespace
}  // namespace hilt::fleet
