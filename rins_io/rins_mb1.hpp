#pragma once
// ICD RINS-MB-1 (the unit's Modbus interface) as data: its register map and the RTU link budget
// (ICD, Throughput). Shared by the unit link (modbus_unit_link.hpp) and the simulated unit's
// server (sim/unit_modbus_server.hpp). No libmodbus here.
#include <cstdint>
#include <string>

namespace hilt::rins_io::mb1 {

// Holding registers (0-based addresses).
inline constexpr int kIcdRevision = 0;   // 0x0101
inline constexpr int kNavRate = 1;       // Hz
inline constexpr int kRecordSize = 2;    // registers per record: 42 (NAV) or 68 (NAV + IMU)
inline constexpr int kFifoDepth = 3;     // records
inline constexpr int kSerialNumber = 4;  // 8 registers, 16 ASCII bytes NUL padded
inline constexpr int kFirmware = 12;
inline constexpr int kBootId = 13;
inline constexpr int kIdentityCount = 14;   // registers 0..13
inline constexpr int kOldestCounter = 100;  // u32, high word first
inline constexpr int kFifoCount = 102;
inline constexpr int kOverflowCount = 103;
inline constexpr int kLatestStatus = 104;
inline constexpr int kWindow = 200;  // 200-201 first counter, 202 n, 203 overflow, 204.. records
inline constexpr int kWindowHeader = 4;
inline constexpr int kMaxWindowRegisters = 125;
inline constexpr int kAckCounter = 300;  // u32, high word first
inline constexpr int kRecords = 310;     // bit 0 NAV (always), bit 1 IMU after each NAV
inline constexpr int kCommand = 400;     // 400 id, 401 sequence, 402.. parameters
inline constexpr int kCommandHeader = 2;
inline constexpr int kLastSequence = 450;
inline constexpr int kLastResult = 451;

inline constexpr std::uint16_t kRevision = 0x0101;
inline constexpr int kNavRecord = 42;     // 84-byte NAV payload
inline constexpr int kNavImuRecord = 68;  // NAV then the 52-byte IMU payload
inline constexpr std::uint16_t kRecordsNav = 1u << 0;
inline constexpr std::uint16_t kRecordsImu = 1u << 1;
inline constexpr double kBootS = 2.0;            // exception 6 for up to this long after power-up
inline constexpr double kCommandAnswerS = 0.05;  // 450 is set within this of the write

// Records in one window: 2 of 42 registers, 1 of 68.
constexpr int records_per_window(int record_registers) noexcept {
  return record_registers > 0 ? (kMaxWindowRegisters - kWindowHeader) / record_registers : 0;
}
constexpr int window_registers(int record_registers) noexcept {
  return kWindowHeader + records_per_window(record_registers) * record_registers;
}

// The ICD's arithmetic for one FC 23 poll of a full window over RTU.
struct RtuBudget {
  int request_bytes = 0;   // 17
  int response_bytes = 0;  // 181 for two 42-register records
  int bits_per_byte = 0;   // start + 8 data + parity + stop bits: 11 for 8E1
  double poll_s = 0;       // wire time plus two inter-frame silences
  double records_per_s = 0;
};
RtuBudget rtu_budget(unsigned baud, int bits_per_byte, int record_registers) noexcept;

// Empty when the link carries `rate_hz` records/s; else why not and which baud would, e.g. "at
// 230400 baud a 2-record FC 23 poll takes 12.9 ms ...; use baud=460800".
std::string rtu_budget_problem(unsigned baud, int bits_per_byte, int record_registers,
                               double rate_hz);

}  // namespace hilt::rins_io::mb1
