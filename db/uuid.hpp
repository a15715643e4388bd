#pragma once
// UUIDs of runs and stations (RFC 9562 version 7): 48 bits of Unix time in milliseconds, then
// random bits, so that run UUIDs sort roughly by creation time and never need a central
// allocator. Text form: lower-case 8-4-4-4-12 hex.
#include <cstdint>
#include <string>
#include <string_view>

namespace hilt::db {

// A version-7 UUID for the current time.
std::string uuid_v7();
// A version-7 UUID for `unix_ms` (random bits from the kernel's generator).
std::string uuid_v7_at(std::int64_t unix_ms);
// True for the canonical text form of any UUID (hex digits and dashes at their places).
bool is_uuid(std::string_view text) noexcept;

}  // namespace hilt::db
