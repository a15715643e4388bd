#include "turntable/acl_reply.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "core/error.hpp"

namespace hilt::turntable {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && (std::isspace(static_cast<unsigned char>(s.back())) || s.back() == '\0'))
    s.remove_suffix(1);
  return s;
}

std::string upper(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return out;
}

// `text` is `word` or a leading part of it (at least one letter).
bool abbreviates(const std::string& text, std::string_view word) {
  return !text.empty() && text.size() <= word.size() && word.substr(0, text.size()) == text;
}

}  // namespace

std::vector<std::string> split_results(std::string_view reply, char separator) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = reply.find(separator, start);
    out.emplace_back(trim(reply.substr(start, end - start)));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  if (out.size() > 1 && out.back().empty()) out.pop_back();  // a trailing ';'
  return out;
}

double parse_acl_number(std::string_view text, std::string_view what) {
  const std::string_view t = trim(text);
  std::string compact;
  for (char c : t)
    if (c != ' ') compact += c;  // NRf allows white space around the exponent
  if (!compact.empty() && compact.front() == '+') compact.erase(0, 1);
  double value = 0;
  const auto [end, ec] = std::from_chars(compact.data(), compact.data() + compact.size(), value);
  if (compact.empty() || ec != std::errc() || end != compact.data() + compact.size() ||
      !std::isfinite(value))
    throw Error(fmt::format("{}: '{}' is not a number", what, std::string(t)));
  return value;
}

AclMode parse_acl_mode(std::string_view text, std::string_view what) {
  const std::string t = upper(trim(text));
  if (t.empty()) throw Error(fmt::format("{}: empty mode", what));
  if (abbreviates(t, "OFF")) return AclMode::kOff;
  if (abbreviates(t, "POSITION")) return AclMode::kPosition;
  if (abbreviates(t, "RATE") || t == "RRATE") return AclMode::kRate;
  for (std::string_view other : {"ARATE", "SYNTHESIS", "TRACK", "HOME", "ABORT"})
    if (abbreviates(t, other)) return AclMode::kOther;
  throw Error(fmt::format("{}: '{}' is not a mode", what, t));
}

AclInterlock parse_acl_interlock(std::string_view text, std::string_view what) {
  const std::string t = upper(trim(text));
  if (t == "CLOSED" || abbreviates(t, "CLOSE")) return AclInterlock::kClosed;
  if (abbreviates(t, "OPEN")) return AclInterlock::kOpen;
  if (abbreviates(t, "FAULT")) return AclInterlock::kFault;
  throw Error(fmt::format("{}: '{}' is not an interlock state (Close, Open, Fault)", what, t));
}

const char* to_string(AclMode mode) noexcept {
  switch (mode) {
    case AclMode::kOff:
      return "Off";
    case AclMode::kPosition:
      return "Position";
    case AclMode::kRate:
      return "Rate";
    case AclMode::kOther:
      return "another mode";
  }
  return "?";
}

}  // namespace hilt::turntable
