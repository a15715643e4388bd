#include "db/utc_time.hpp"

#include <cctype>

#include "core/error.hpp"

namespace hilt::db {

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
