// A third-party Modbus client (Debian's python3-pymodbus) drives the simulated table by the
// documented map alone. Skipped when pymodbus is not installed.
#include <gtest/gtest.h>

#include <string>

#include "served_table.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/pymodbus.hpp"

namespace hilt::turntable {
namespace {

using hilt::testing::python_with_pymodbus;
using hilt::testing::run_program;

TEST(ThirdPartyClient, PymodbusDrivesTheSimulatedTable) {
  const std::string python = python_with_pymodbus();
  if (python.empty())
    GTEST_SKIP() << "python3-pymodbus is not installed (scripts/dev setup installs it)";
  testing::ServedTable table;
  const hilt::testing::ProgramResult drive =
      run_program({python, HILT_SOURCE_DIR "/tests/turntable/pymodbus_drive.py",
                   std::to_string(table.server().port()), "37.5"});
  EXPECT_EQ(drive.exit_code, 0) << drive.out << drive.err;
  EXPECT_NEAR(table.axis(1).angle_deg, 37.5, 1e-3);
  EXPECT_FALSE(table.server().remote_enabled());
  EXPECT_EQ(table.server().fault_code(), 0);
}

}  // namespace
}  // namespace hilt::turntable
