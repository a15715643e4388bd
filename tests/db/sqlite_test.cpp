#include "db/sqlite.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "tests/db/temp_dir.hpp"

namespace hilt::db::sqlite {
namespace {

using ::testing::HasSubstr;

std::int64_t count_rows(Database& db) {
  Statement q(db, "SELECT COUNT(*) FROM t");
  q.step();
  return q.get_int64(0);
}

TEST(Transaction, RollsBackInDestructorUnlessCommitted) {
  testing::TempDir dir;
  Database db(dir.file("t.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.exec("CREATE TABLE t (x INTEGER)");
  {
    Transaction transaction(db);
    Statement(db, "INSERT INTO t VALUES (?)").bind(1, 1).run();
  }  // not committed
  EXPECT_EQ(count_rows(db), 0);
  {
    Transaction transaction(db);
    Statement(db, "INSERT INTO t VALUES (?)").bind(1, 2).run();
    transaction.commit();
  }
  EXPECT_EQ(count_rows(db), 1);
  // An exception inside the scope rolls back too.
  try {
    Transaction transaction(db);
    Statement(db, "INSERT INTO t VALUES (?)").bind(1, 3).run();
    Statement(db, "INSERT INTO no_such_table VALUES (1)");
    FAIL() << "prepare of a missing table must throw";
  } catch (const DbError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no such table"));
  }
  EXPECT_EQ(count_rows(db), 1);
}

TEST(Statement, BindsAndReadsBackTypesVerbatim) {
  testing::TempDir dir;
  Database db(dir.file("t.db"), SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  db.exec("CREATE TABLE t (i INTEGER, d REAL, s TEXT, n REAL)");
  const std::string text = "a'b\";c -- d\xc2\xb0";
  Statement(db, "INSERT INTO t VALUES (?, ?, ?, ?)")
      .bind(1, std::int64_t{-9007199254740993})
      .bind(2, 3.5e-4)
      .bind(3, text)
      .bind(4, std::optional<double>{})
      .run();
  Statement q(db, "SELECT i, d, s, n FROM t");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.get_int64(0), -9007199254740993);
  EXPECT_EQ(q.get_double(1), 3.5e-4);
  EXPECT_EQ(q.get_text(2), text);
  EXPECT_TRUE(q.is_null(3));
  EXPECT_TRUE(std::isnan(q.get_double(3)));
  EXPECT_FALSE(q.get_optional_double(3).has_value());
  EXPECT_FALSE(q.step());
}

TEST(Database, ErrorsNameTheFile) {
  testing::TempDir dir;
  const auto missing = dir.file("missing.db");
  try {
    Database db(missing, SQLITE_OPEN_READWRITE);  // no CREATE
    FAIL() << "opening a missing file without CREATE must throw";
  } catch (const DbError& e) {
    EXPECT_THAT(e.what(), HasSubstr(missing.string()));
  }
  EXPECT_FALSE(std::filesystem::exists(missing));
}

}  // namespace
}  // namespace hilt::db::sqlite
