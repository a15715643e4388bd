#include "rins_io/rins_mb1.hpp"

#include <array>
#include <cstdio>

namespace hilt::rins_io::mb1 {
namespace {

// The silence between RTU frames: 3.5 characters, fixed at 1.75 ms above 19200 baud (Modbus over
// serial line, 2.5.1.1; the ICD's figure).
double silence_s(unsigned baud, int bits_per_byte) noexcept {
  return baud > 19200 ? 1.75e-3 : 3.5 * bits_per_byte / static_cast<double>(baud);
}

constexpr std::array<unsigned, 5> kFasterBauds = {460800, 500000, 576000, 921600, 1000000};

}  // namespace

RtuBudget rtu_budget(unsigned baud, int bits_per_byte, int record_registers) noexcept {
  RtuBudget b;
  const int n = records_per_window(record_registers);
  // address, function, read start/count, write start/count, byte count, 2 registers, CRC.
  b.request_bytes = 1 + 1 + 4 + 4 + 1 + 4 + 2;
  // address, function, byte count, the window, CRC.
  b.response_bytes = 1 + 1 + 1 + 2 * window_registers(record_registers) + 2;
  b.bits_per_byte = bits_per_byte;
  const double wire =
      (b.request_bytes + b.response_bytes) * bits_per_byte / static_cast<double>(baud);
  b.poll_s = wire + 2 * silence_s(baud, bits_per_byte);
  b.records_per_s = b.poll_s > 0 ? n / b.poll_s : 0;
  return b;
}

std::string rtu_budget_problem(unsigned baud, int bits_per_byte, int record_registers,
                               double rate_hz) {
  const RtuBudget b = rtu_budget(baud, bits_per_byte, record_registers);
  if (b.records_per_s >= rate_hz) return {};
  const int n = records_per_window(record_registers);
  std::string would;
  for (unsigned faster : kFasterBauds) {
    const RtuBudget f = rtu_budget(faster, bits_per_byte, record_registers);
    if (faster > baud && f.records_per_s >= rate_hz) {
      char text[96];
      std::snprintf(text, sizeof text, "use baud=%u (%.0f records/s)", faster, f.records_per_s);
      would = text;
      break;
    }
  }
  if (would.empty())
    would = "no RTU baud rate carries it with " + std::to_string(record_registers) +
            "-register records: use Modbus TCP" +
            (record_registers == kNavImuRecord ? ", or NAV records only (imu=off)" : "");
  char text[320];
  std::snprintf(text, sizeof text,
                "at %u baud a %d-record FC 23 poll takes %.2f ms (%d + %d bytes of %d bits, plus "
                "2 x %.2f ms of silence): at most %.0f records/s, less than the unit's %.0f Hz "
                "NAV (ICD RINS-MB-1, Throughput); ",
                baud, n, b.poll_s * 1e3, b.request_bytes, b.response_bytes, b.bits_per_byte,
                silence_s(baud, bits_per_byte) * 1e3, b.records_per_s, rate_hz);
  return text + would;
}

}  // namespace hilt::rins_io::mb1
