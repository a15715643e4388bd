// The defaults a command line falls back on: a flag, then the environment, then the station file
// or the built-in default.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include "core/error.hpp"
#include "harness/cli/terminal/defaults.hpp"

namespace hilt::terminal {
namespace {

using ::testing::HasSubstr;

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    value ? ::setenv(name, value, 1) : ::unsetenv(name);
  }
  ~ScopedEnv() { old_ ? ::setenv(name_, old_->c_str(), 1) : ::unsetenv(name_); }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(ResolveDatabasePath, FlagThenEnvironmentThenDefault) {
  ScopedEnv unset(kDbEnv, nullptr);
  EXPECT_EQ(resolve_database_path(std::nullopt), std::filesystem::path("hilt.db"));
  ScopedEnv env(kDbEnv, "/tmp/from-env.db");
  EXPECT_EQ(resolve_database_path(std::nullopt), std::filesystem::path("/tmp/from-env.db"));
  EXPECT_EQ(resolve_database_path(""), std::filesystem::path("/tmp/from-env.db"));
  EXPECT_EQ(resolve_database_path("x.db"), std::filesystem::path("x.db"));
}

TEST(ResolveFleetTarget, FlagThenEnvironmentThenStationFile) {
  ScopedEnv env(kFleetUrlEnv, "postgresql://env@h/db");
  EXPECT_EQ(
      resolve_fleet_target("postgresql://flag@h/db", "postgresql://st@h/db", "s.yaml")->source,
      "--fleet-url");
  EXPECT_EQ(resolve_fleet_target(std::nullopt, "postgresql://st@h/db", "s.yaml")->url,
            "postgresql://env@h/db");
  ScopedEnv unset(kFleetUrlEnv, nullptr);
  const auto station = resolve_fleet_target(std::nullopt, "postgresql://st@h/db", "s.yaml");
  ASSERT_TRUE(station.has_value());
  EXPECT_EQ(station->source, "station file s.yaml");
  EXPECT_FALSE(resolve_fleet_target(std::nullopt, "", "").has_value());
  try {
    require_fleet_target(std::nullopt);
    FAIL() << "no server named must be an error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("HILT_FLEET_URL"));
  }
}

TEST(ResolveOperator, FlagThenUserThenUnknown) {
  ScopedEnv user("USER", "ann");
  EXPECT_EQ(resolve_operator("bob"), "bob");
  EXPECT_EQ(resolve_operator(std::nullopt), "ann");
  ScopedEnv nobody("USER", nullptr);
  EXPECT_EQ(resolve_operator(""), "unknown");
}

}  // namespace
}  // namespace hilt::terminal
