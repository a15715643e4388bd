#include "harness/panel/access.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace hilt::panel {

std::string random_hex(std::size_t bytes) {
  std::string raw(bytes, '\0');
  std::size_t got = 0;
  while (got < bytes) {
    const ssize_t n = ::getrandom(raw.data() + got, bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw Error(std::string("getrandom: ") + std::strerror(errno));
    got += static_cast<std::size_t>(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * bytes);
  for (unsigned char c : raw) {
    hex.push_back(kHex[c >> 4]);
    hex.push_back(kHex[c & 15]);
  }
  return hex;
}

bool constant_time_equal(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  return diff == 0;
}

std::filesystem::path token_path_for(const std::filesystem::path& db_path) {
  const std::filesystem::path abs = std::filesystem::absolute(db_path);
  return abs.parent_path() / (abs.stem().string() + ".panel-token");
}

TokenFile load_or_create_token(const std::filesystem::path& path) {
  // Created exclusively with 0600 from the start: never a moment when others could read it.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd >= 0) {
    const std::string token = random_hex(24);
    const std::string line = token + "\n";
    const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size()) &&
                    ::fsync(fd) == 0;
    ::close(fd);
    if (!ok) throw InputError(path.string() + ": cannot write the panel's access token");
    return {token, true};
  }
  if (errno != EEXIST)
    throw InputError(path.string() +
                     ": cannot create the panel's access token: " + std::strerror(errno));
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    throw InputError(path.string() + ": the panel's access token is not a regular file");
  if ((st.st_mode & 077) != 0)
    throw InputError(path.string() + ": the panel's access token is readable by others (mode " +
                     [&] {
                       std::ostringstream m;
                       m << std::oct << (st.st_mode & 0777);
                       return m.str();
                     }() +
                     "); chmod 600 it or delete it for a new one");
  std::ifstream in(path);
  std::string token;
  std::getline(in, token);
  if (token.size() < 32 || token.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw InputError(path.string() +
                     ": does not hold a panel access token (delete it for a new one)");
  return {token, false};
}

std::string host_of(std::string_view host_header) {
  std::string h(host_header);
  std::transform(h.begin(), h.end(), h.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!h.empty() && h.front() == '[') {
    const auto close = h.find(']');
    return close == std::string::npos ? std::string() : h.substr(1, close - 1);
  }
  const auto colon = h.find(':');
  return colon == std::string::npos ? h : h.substr(0, colon);
}

bool host_allowed(std::string_view host_header, const AccessPolicy& policy) {
  const std::string host = host_of(host_header);
  if (host.empty()) return false;
  if (host == "localhost") return true;
  boost::system::error_code ec;
  boost::asio::ip::make_address(host, ec);
  if (!ec) return true;
  return std::find(policy.allowed_hosts.begin(), policy.allowed_hosts.end(), host) !=
         policy.allowed_hosts.end();
}

bool origin_allowed(std::string_view origin, std::string_view host_header) noexcept {
  if (host_header.empty() || origin.size() != 7 + host_header.size()) return false;
  if (origin.substr(0, 7) != "http://") return false;
  for (std::size_t i = 0; i < host_header.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(origin[7 + i])) !=
        std::tolower(static_cast<unsigned char>(host_header[i])))
      return false;
  return true;
}

std::optional<std::string> cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view part = header.substr(0, semi);
    header = semi == std::string_view::npos ? std::string_view() : header.substr(semi + 1);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    const auto eq = part.find('=');
    if (eq != std::string_view::npos && part.substr(0, eq) == name)
      return std::string(part.substr(eq + 1));
  }
  return std::nullopt;
}

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '+') {
      out.push_back(' ');
    } else if (c == '%') {
      if (i + 2 >= text.size() || !std::isxdigit(static_cast<unsigned char>(text[i + 1])) ||
          !std::isxdigit(static_cast<unsigned char>(text[i + 2])))
        return std::nullopt;
      out.push_back(static_cast<char>(std::stoi(std::string(text.substr(i + 1, 2)), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::optional<std::string> query_value(std::string_view query, std::string_view name) {
  while (!query.empty()) {
    const auto amp = query.find('&');
    std::string_view part = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const auto eq = part.find('=');
    const std::string_view key = part.substr(0, eq);
    if (key != name) continue;
    if (eq == std::string_view::npos) return std::string();
    std::optional<std::string> value = percent_decode(part.substr(eq + 1));
    if (!value)
      throw InputError("query parameter '" + std::string(name) + "': a malformed %-escape");
    return value;
  }
  return std::nullopt;
}

}  // namespace hilt::panel
