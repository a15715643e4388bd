#pragma once
// The panel's access checks (docs/panel.md "Security": it moves hardware). Beyond loopback every
// request and the WebSocket handshake must carry the access token; the Host header must name this
// server (DNS rebinding); a WebSocket's and a POST's Origin must be this server's; secrets compare
// in constant time.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hilt::panel {

// `bytes` random bytes from the OS's generator, as lowercase hex. Throws hilt::Error.
std::string random_hex(std::size_t bytes);

bool constant_time_equal(std::string_view a, std::string_view b) noexcept;

// The access token beside the database: hilt.db -> hilt.panel-token.
std::filesystem::path token_path_for(const std::filesystem::path& db_path);

struct TokenFile {
  std::string token;
  bool created = false;  // generated now: print it once
};
// Reads the token, or creates the file (mode 0600, exclusively) with a new one. A file that is
// readable by others or does not hold a token is refused (hilt::InputError naming it).
TokenFile load_or_create_token(const std::filesystem::path& path);

struct AccessPolicy {
  std::optional<std::string> token;        // required on every request when set
  std::vector<std::string> allowed_hosts;  // host names besides IP literals and localhost
};

// The Host header's host part, lowercased, without the port ("[::1]:8080" -> "::1").
std::string host_of(std::string_view host_header);
// Host: an IP literal, localhost, or one of the allowed names (any port). A name that is not ours
// is a page served through someone else's domain (DNS rebinding): refused.
bool host_allowed(std::string_view host_header, const AccessPolicy& policy);
// Origin must be this very server as the browser reached it: "http://" + the Host header.
bool origin_allowed(std::string_view origin, std::string_view host_header) noexcept;

// The value of cookie `name` in a Cookie header.
std::optional<std::string> cookie_value(std::string_view cookie_header, std::string_view name);
// The value of `name` in a query string "a=1&b=2" (percent-decoded; + is a space); a malformed
// escape is a hilt::InputError naming the parameter.
std::optional<std::string> query_value(std::string_view query, std::string_view name);
// Percent-decoding; nullopt for a malformed escape.
std::optional<std::string> percent_decode(std::string_view text);

}  // namespace hilt::panel
