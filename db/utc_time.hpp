#pragma once
// UTC times as the results database stores them: ISO-8601 text, which sorts as time does.
#include <cstdint>
#include <string>
#include <string_view>

namespace hilt::db {

// Current UTC time as "YYYY-MM-DDTHH:MM:SS.mmmZ".
std::string utc_now();
// The same text for a time given as milliseconds since 1970 (negative: before).
std::string utc_text_from_unix_ms(std::int64_t ms);
// Accepts YYYY-MM-DD, YYYY-MM-DDTHH:MM[:SS[.fff]][Z] (or a space for T); returns the prefix form
// used for comparisons with stored times. Throws hilt::InputError naming the text.
std::string normalize_utc(std::string_view text);

}  // namespace hilt::db
