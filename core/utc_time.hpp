#pragma once
// UTC times as hilt writes them everywhere (records, capture sidecars, reports): ISO-8601 text,
// "YYYY-MM-DDTHH:MM:SS.mmmZ", which sorts as time does.
#include <chrono>
#include <cstdint>
#include <string>

namespace hilt {

// The text for a time given as milliseconds since 1970 (negative: before); to the second
// ("...:SSZ") when `with_ms` is false.
std::string utc_text_from_unix_ms(std::int64_t ms, bool with_ms = true);
std::string utc_text(std::chrono::system_clock::time_point t, bool with_ms = true);
// The current UTC time.
std::string utc_now(bool with_ms = true);

}  // namespace hilt
