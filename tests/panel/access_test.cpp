// The panel's access checks: Host (DNS rebinding), Origin, cookies and query values, the token
// file's mode.
#include "harness/panel/access.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

#include "core/error.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::panel {
namespace {

using ::testing::HasSubstr;

TEST(PanelAccess, HostMustBeAnAddressLocalhostOrAnAllowedName) {
  AccessPolicy policy;
  policy.allowed_hosts = {"station-3.lab"};
  EXPECT_TRUE(host_allowed("127.0.0.1:8080", policy));
  EXPECT_TRUE(host_allowed("localhost:8080", policy));
  EXPECT_TRUE(host_allowed("LOCALHOST", policy));
  EXPECT_TRUE(host_allowed("[::1]:8080", policy));
  EXPECT_TRUE(host_allowed("192.0.2.7:80", policy));
  EXPECT_TRUE(host_allowed("station-3.lab:8080", policy));
  // A rebinding attacker's name resolving to us, and no Host at all.
  EXPECT_FALSE(host_allowed("evil.example:8080", policy));
  EXPECT_FALSE(host_allowed("127.0.0.1.evil.example", policy));
  EXPECT_FALSE(host_allowed("", policy));
  EXPECT_EQ(host_of("[::1]:8080"), "::1");
  EXPECT_EQ(host_of("Station-3.LAB:80"), "station-3.lab");
}

TEST(PanelAccess, OriginMustBeThisServerAsReached) {
  EXPECT_TRUE(origin_allowed("http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_TRUE(origin_allowed("http://LocalHost:8080", "localhost:8080"));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:8081", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed("http://evil.example", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed("https://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed("null", "127.0.0.1:8080"));
  EXPECT_FALSE(origin_allowed("http://127.0.0.1:8080", ""));
}

TEST(PanelAccess, CookiesAndQueryValues) {
  EXPECT_EQ(cookie_value("a=1; hilt_client=abc; b=2", "hilt_client"), "abc");
  EXPECT_EQ(cookie_value("hilt_client_x=1", "hilt_client"), std::nullopt);
  EXPECT_EQ(query_value("unit=SN%2F1&status=passed", "unit"), "SN/1");
  EXPECT_EQ(query_value("unit=a+b", "unit"), "a b");
  EXPECT_EQ(query_value("unit=", "unit"), "");
  EXPECT_EQ(query_value("units=x", "unit"), std::nullopt);
  try {
    query_value("unit=%G1", "unit");
    FAIL() << "a malformed escape was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("query parameter 'unit': a malformed %-escape"));
  }
  EXPECT_TRUE(constant_time_equal("abc", "abc"));
  EXPECT_FALSE(constant_time_equal("abc", "abd"));
  EXPECT_FALSE(constant_time_equal("abc", "abcd"));
}

TEST(PanelAccess, TokenIsCreatedOnceWithMode0600AndAWideFileIsRefused) {
  testing::TempDir dir;
  const auto path = token_path_for(dir.file("station.db"));
  EXPECT_EQ(path.filename(), "station.panel-token");
  const TokenFile first = load_or_create_token(path);
  EXPECT_TRUE(first.created);
  EXPECT_EQ(first.token.size(), 48u);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const TokenFile again = load_or_create_token(path);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(again.token, first.token);
  EXPECT_NE(random_hex(24), first.token);
  ::chmod(path.c_str(), 0644);
  try {
    load_or_create_token(path);
    FAIL() << "a token readable by others was used";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("readable by others (mode 644)"));
  }
  ::chmod(path.c_str(), 0600);
  std::ofstream(path) << "not a token\n";
  EXPECT_THROW(load_or_create_token(path), InputError);
}

}  // namespace
}  // namespace hilt::panel
