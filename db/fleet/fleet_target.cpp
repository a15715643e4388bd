#include "db/fleet/fleet_target.hpp"

#include <libpq-fe.h>

#include <cstdlib>
#include <map>
#include <memory>

#include "core/error.hpp"

namespace hilt::fleet {
namespace {

struct OptionsDeleter {
  void operator()(PQconninfoOption* options) const noexcept { PQconninfoFree(options); }
};

// Masks the "secret" of every "scheme://user:secret@" and the value of every "password=".
std::string mask_url_passwords(std::string text) {
  for (std::size_t at = text.find("://"); at != std::string::npos; at = text.find("://", at + 3)) {
    const std::size_t start = at + 3;
    const std::size_t end = text.find_first_of("/?@ \t\n\"'", start);
    if (end == std::string::npos || text[end] != '@') continue;
    const std::size_t colon = text.find(':', start);
    if (colon != std::string::npos && colon < end) text.replace(colon + 1, end - colon - 1, "***");
  }
  for (std::size_t at = text.find("password="); at != std::string::npos;
       at = text.find("password=", at + 9)) {
    const std::size_t start = at + 9;
    const std::size_t end = text.find_first_of("& \t\n\"'", start);
    text.replace(start, (end == std::string::npos ? text.size() : end) - start, "***");
  }
  return text;
}

// The keywords libpq reads from `url`; throws InputError naming the source.
std::map<std::string, std::string> parse(const FleetTarget& target) {
  char* error = nullptr;
  std::unique_ptr<PQconninfoOption, OptionsDeleter> options(
      PQconninfoParse(target.url.c_str(), &error));
  if (!options) {
    std::string why = error != nullptr ? error : "out of memory";
    PQfreemem(error);
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    throw InputError("fleet URL from " + target.source + " is not a PostgreSQL connection (" +
                     mask_url_passwords(why) + "); expected postgresql://USER@HOST:PORT/DATABASE");
  }
  std::map<std::string, std::string> values;
  for (const PQconninfoOption* o = options.get(); o->keyword != nullptr; ++o)
    if (o->val != nullptr && *o->val != '\0') values[o->keyword] = o->val;
  return values;
}

}  // namespace

std::string FleetTarget::display() const {
  const std::map<std::string, std::string> values = parse(*this);
  auto value = [&](const char* key) {
    const auto it = values.find(key);
    return it == values.end() ? std::string() : it->second;
  };
  std::string text = "postgresql://";
  if (!value("user").empty()) text += value("user") + "@";
  text += !value("host").empty() ? value("host") : value("hostaddr");
  if (!value("port").empty()) text += ":" + value("port");
  text += "/" + value("dbname");
  return mask_url_passwords(text);
}

std::optional<FleetTarget> station_fleet_target(const std::string& station_url,
                                                const std::string& station_file) {
  if (station_url.empty()) return std::nullopt;
  return FleetTarget{station_url, "station file " + station_file};
}

std::string without_password(const std::string& text, const FleetTarget& target) {
  std::string out = mask_url_passwords(text);
  char* error = nullptr;
  std::unique_ptr<PQconninfoOption, OptionsDeleter> options(
      PQconninfoParse(target.url.c_str(), &error));
  PQfreemem(error);
  if (!options) return out;
  for (const PQconninfoOption* o = options.get(); o->keyword != nullptr; ++o) {
    if (std::string_view(o->keyword) != "password" || o->val == nullptr || *o->val == '\0')
      continue;
    const std::string secret = o->val;
    for (std::size_t at = out.find(secret); at != std::string::npos; at = out.find(secret, at + 3))
      out.replace(at, secret.size(), "***");
  }
  return out;
}

}  // namespace hilt::fleet
