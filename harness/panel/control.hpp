#pragma once
// Who is looking at the panel, and which one browser controls the station (docs/panel.md: one
// controlling browser; the others are read-only viewers until control is released or taken over
// explicitly). A client is a browser (a cookie): its id is a secret (the cookie), its tag is what
// the others may see; each has its own CSRF token for POSTs. Used on the server's thread only.
#include <chrono>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace hilt::panel {

struct Client {
  std::string id;    // the cookie value
  std::string tag;   // public: shown to the others
  std::string csrf;  // required in X-Hilt-CSRF on every POST
  std::string address;
  std::chrono::steady_clock::time_point last_seen;
};

class Control {
 public:
  explicit Control(std::size_t max_clients = 1000) : max_clients_(max_clients) {}

  // The client of this cookie, or a new one (the oldest is forgotten beyond max_clients).
  Client& client(const std::optional<std::string>& cookie_id, const std::string& address,
                 bool* created = nullptr);
  const Client* find(const std::string& id) const;

  bool controls(const Client& c) const { return holder_ && *holder_ == c.id; }
  bool held() const { return holder_.has_value(); }
  // Takes control when nobody holds it (or this client does); false when another client does.
  bool take(const Client& c);
  // Takes control from whoever holds it (explicit, confirmed by the operator).
  void take_over(const Client& c);
  // Releases control if this client holds it.
  void release(const Client& c);

  // { held, holder: tag, holder_address, since_utc } for everyone.
  nlohmann::json view() const;

 private:
  std::size_t max_clients_;
  std::map<std::string, Client> clients_;
  std::optional<std::string> holder_;
  std::string since_utc_;
};

}  // namespace hilt::panel
