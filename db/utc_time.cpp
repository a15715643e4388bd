#include "db/utc_time.hpp"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "core/error.hpp"

namespace hilt::db {

std::string utc_text_from_unix_ms(std::int64_t ms) {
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
  std::snprintf(out, sizeof out, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<int>(millis));
  return out;
}

std::string utc_now() {
  using namespace std::chrono;
  return utc_text_from_unix_ms(
      duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count());
}

std::string normalize_utc(std::string_view text) {
  // Shape: YYYY-MM-DD, then optionally [T ]HH:MM, :SS, .f+, Z. Digits where digits belong.
  const auto bad = [&]() -> hilt::InputError {
    return hilt::InputError("invalid date '" + std::string(text) +
                            "' (expected UTC YYYY-MM-DD or YYYY-MM-DDTHH:MM[:SS])");
  };
  std::string s(text);
  if (!s.empty() && (s.back() == 'Z' || s.back() == 'z')) s.pop_back();
  if (s.size() > 10 && s[10] == ' ') s[10] = 'T';
  const std::string_view shape = "dddd-dd-ddTdd:dd:dd";
  if (s.size() < 10) throw bad();
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char expected = i < shape.size() ? shape[i] : (i == shape.size() ? '.' : 'd');
    const bool ok =
        expected == 'd' ? std::isdigit(static_cast<unsigned char>(s[i])) != 0 : s[i] == expected;
    if (!ok) throw bad();
  }
  if (s.size() != 10 && s.size() != 16 && s.size() < 19) throw bad();
  if (s.size() == 20) throw bad();  // a '.' without digits
  const int month = std::stoi(s.substr(5, 2));
  const int day = std::stoi(s.substr(8, 2));
  if (month < 1 || month > 12 || day < 1 || day > 31) throw bad();
  return s;
}

}  // namespace hilt::db
