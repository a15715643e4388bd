#pragma once
// How long a test's client watches for another host's heartbeat before enabling a simulated table
// nobody else drives: the check still runs, without the 600 ms default (docs/turntable.md). Its
// refusal is tested at full length against a pymodbus writer
// (tests/interop/foreign_master_test.cpp).
namespace hilt::testing {

inline constexpr int kQuickWatchMs = 50;
inline constexpr double kQuickWatchS = kQuickWatchMs / 1000.0;

}  // namespace hilt::testing
