#include "core/utc_time.hpp"

#include <cstdio>
#include <ctime>

namespace hilt {

std::string utc_text_from_unix_ms(std::int64_t ms, bool with_ms) {
  std::int64_t seconds = ms / 1000;
  std::int64_t millis = ms % 1000;
  if (millis < 0) {
    millis += 1000;
    --seconds;
  }
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char out[96];  // room for any int fields (-Wformat-truncation); 24 characters are used
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02d", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec);
  std::string text = out;
  if (with_ms) {
    std::snprintf(out, sizeof out, ".%03d", static_cast<int>(millis));
    text += out;
  }
  return text + "Z";
}

std::string utc_text(std::chrono::system_clock::time_point t, bool with_ms) {
  return utc_text_from_unix_ms(
      std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count(), with_ms);
}

std::string utc_now(bool with_ms) { return utc_text(std::chrono::system_clock::now(), with_ms); }

}  // namespace hilt
