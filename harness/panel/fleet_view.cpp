#include "harness/panel/fleet_view.hpp"

#include "core/error.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::panel {

nlohmann::json fleet_view(const db::ResultsStore& store,
                          const std::optional<fleet::FleetTarget>& fleet) {
  nlohmann::json view = nlohmann::json::parse(report::sync_status_json(store.fleet_sync_status()));
  // The server the next run uploads to, shown without any password.
  const std::optional<fleet::FleetTarget>& target = fleet;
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

}  // namespace hilt::panel
