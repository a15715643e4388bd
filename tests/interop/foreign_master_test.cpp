// Another host driving the same TT-MB-1 table: a pymodbus script written from the ICD alone
// (pymodbus_foreign_master.py) writes the heartbeat as a host with remote control does; `hilt run`
// refuses before enabling anything, naming the evidence, and the table is untouched. Skipped
// without pymodbus.
#include "tests/integration/hilt_sim_fixture.hpp"
#include "tests/support/pymodbus.hpp"

namespace hilt {
namespace {

const std::string kForeign = HILT_SOURCE_DIR "/tests/interop/pymodbus_foreign_master.py";

class ForeignMaster : public HiltSimRunTest {};

TEST_F(ForeignMaster, HiltRunRefusesATableWhoseHeartbeatAnotherHostWrites) {
  const std::string python = testing::python_with_pymodbus();
  if (python.empty()) GTEST_SKIP() << "python3-pymodbus is not installed";
  ChildProcess foreign({python, kForeign, std::to_string(port_)});
  const std::optional<std::string> line = foreign.read_line(20s);
  ASSERT_TRUE(line && *line == "writing") << foreign.err();
  ChildProcess run(run_args());
  const std::optional<int> code = run.wait(60s);
  ASSERT_TRUE(code);
  EXPECT_EQ(*code, 2) << run.out() << run.err();
  EXPECT_THAT(run.err() + run.out(),
              HasSubstr("enable refused: the heartbeat register 2 changed from"));
  EXPECT_THAT(run.err() + run.out(), HasSubstr("another host is driving the table"));
  foreign.signal(SIGKILL);
  foreign.wait(5s);
  // Untouched: remote control never enabled, nothing moved.
  const turntable::TurntableStatus s = table_status();
  EXPECT_FALSE(s.remote_enabled);
  EXPECT_FALSE(s.any_moving);
  for (const turntable::AxisStatus& a : s.axes) EXPECT_NEAR(a.position_deg, 0, 1e-6);
}

}  // namespace
}  // namespace hilt
