#include "harness/panel/control.hpp"

#include "db/results_store.hpp"
#include "harness/panel/access.hpp"

namespace hilt::panel {

Client& Control::client(const std::optional<std::string>& cookie_id, const std::string& address,
                        bool* created) {
  const auto now = std::chrono::steady_clock::now();
  if (cookie_id) {
    auto it = clients_.find(*cookie_id);
    if (it != clients_.end()) {
      it->second.last_seen = now;
      it->second.address = address;
      if (created) *created = false;
      return it->second;
    }
  }
  if (clients_.size() >= max_clients_) {
    // Forget the client seen longest ago, never the one in control.
    auto oldest = clients_.end();
    for (auto it = clients_.begin(); it != clients_.end(); ++it)
      if (!controls(it->second) &&
          (oldest == clients_.end() || it->second.last_seen < oldest->second.last_seen))
        oldest = it;
    if (oldest != clients_.end()) clients_.erase(oldest);
  }
  Client c{random_hex(16), random_hex(6), random_hex(16), address, now};
  if (created) *created = true;
  const std::string id = c.id;
  return clients_.emplace(id, std::move(c)).first->second;
}

const Client* Control::find(const std::string& id) const {
  auto it = clients_.find(id);
  return it == clients_.end() ? nullptr : &it->second;
}

bool Control::take(const Client& c) {
  if (holder_ && *holder_ != c.id) return false;
  if (!holder_) since_utc_ = db::utc_now();
  holder_ = c.id;
  return true;
}

void Control::take_over(const Client& c) {
  if (holder_ != c.id) since_utc_ = db::utc_now();
  holder_ = c.id;
}

void Control::release(const Client& c) {
  if (holder_ && *holder_ == c.id) holder_.reset();
}

nlohmann::json Control::view() const {
  if (!holder_) return {{"held", false}, {"holder", nullptr}, {"holder_address", nullptr}};
  const Client* h = find(*holder_);
  return {{"held", true},
          {"holder", h ? h->tag : ""},
          {"holder_address", h ? h->address : ""},
          {"since_utc", since_utc_}};
}

}  // namespace hilt::panel
