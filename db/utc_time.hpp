#pragma once
// UTC times as the results database stores them: ISO-8601 text, which sorts as time does.
#include <cstdint>
#include <string>
#include <string_view>

#include "core/utc_time.hpp"

namespace hilt::db {

// Times are written by core's one formatter ("YYYY-MM-DDTHH:MM:SS.mmmZ").
using hilt::utc_now;
using hilt::utc_text_from_unix_ms;

// Accepts YYYY-MM-DD, YYYY-MM-DDTHH:MM[:SS[.fff]][Z] (or a space for T); returns the prefix form
// used for comparisons with stored times. Throws hilt::InputError naming the text.
std::string normalize_utc(std::string_view text);

}  // namespace hilt::db
