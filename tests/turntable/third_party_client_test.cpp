// A third-party Modbus client (Debian's python3-pymodbus) drives the simulated table by the
// documented map alone. Skipped when pymodbus is not installed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

#include "served_table.hpp"

namespace hilt::turntable {
namespace {

// The first interpreter that has pymodbus ("" when none).
std::string python_with_pymodbus() {
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    const std::string probe = std::string(python) + " -c 'import pymodbus' >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return python;
  }
  return "";
}

TEST(ThirdPartyClient, PymodbusDrivesTheSimulatedTable) {
  const std::string python = python_with_pymodbus();
  if (python.empty())
    GTEST_SKIP() << "python3-pymodbus is not installed (scripts/dev setup installs it)";
  testing::ServedTable table;
  const std::string cmd = python + " " HILT_SOURCE_DIR "/tests/turntable/pymodbus_drive.py " +
                          std::to_string(table.server().port()) + " 37.5";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_NEAR(table.axis(1).angle_deg, 37.5, 1e-3);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_EQ(table.server().fault_code(), 0);
}

}  // namespace
}  // namespace hilt::turntable
