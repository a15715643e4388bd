#pragma once
// One real PostgreSQL server for the whole fleet test binary (a gtest Environment: started before
// the first test, removed after the last), and a fresh database on it for each test.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/postgres_server.hpp"

namespace hilt::fleet::testing {

// The server of this test binary; nullptr when PostgreSQL 15 is not installed (tests skip).
hilt::testing::PostgresServer* server();

// A new empty database on the server for the calling test: "hilt_<test name>_<n>".
std::string fresh_database();

#define HILT_NEED_POSTGRES()                                                        \
  do {                                                                              \
    if (::hilt::fleet::testing::server() == nullptr)                                \
      GTEST_SKIP() << "PostgreSQL 15 is not installed (scripts/dev setup adds it)"; \
  } while (false)

}  // namespace hilt::fleet::testing
