#include "harness/panel/fleet_view.hpp"

#include "core/error.hpp"
#include "db/fleet/fleet_target.hpp"
#include "db/formats.hpp"

namespace hilt::harness::panel {

nlohmann::json fleet_view(const db::ResultsStore& store, const Station& station) {
  nlohmann::json view = nlohmann::json::parse(db::sync_status_json(store.fleet_sync_status()));
  // The server the next run uploads to: the same choice hilt run makes (HILT_FLEET_URL, else the
  // station file), shown without any password.
  const std::optional<fleet::FleetTarget> target =
      fleet::resolve_fleet_target(std::nullopt, station.fleet_url, station.source);
  view["configured"] = target.has_value();
  view["server"] = nullptr;
  if (target) {
    try {
      view["server"] = target->display();
    } catch (const InputError& e) {
      view["server"] = std::string("(") + e.what() + ")";
    }
  }
  return view;
}

}  // namespace hilt::harness::panel
