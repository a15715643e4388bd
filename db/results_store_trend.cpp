// ResultsStore's trend query: one measurement's values over the station's runs in time order.
#include "db/results_store.hpp"
#include "db/results_store_impl.hpp"
#include "db/utc_time.hpp"

namespace hilt::db {

std::vector<TrendPoint> ResultsStore::trend_points(const TrendFilter& filter) const {
  // Only the filters that are set go into the SQL; every value is a bound parameter.
  std::string sql =
      "SELECT r.start_utc, r.uuid, r.id, s.name, u.serial_number, u.model, st.name, m.value, "
      "m.unit, m.low_limit, m.high_limit, m.verdict, r.socket FROM measurements m "
      "JOIN runs r ON r.id = m.run_id JOIN steps st ON st.id = m.step_id "
      "JOIN units u ON u.id = r.unit_id JOIN stations s ON s.id = r.station_id "
      "JOIN procedures p ON p.id = r.procedure_id "
      "WHERE m.name = :name AND m.value IS NOT NULL";
  if (filter.step) sql += " AND st.name = :step";
  if (filter.unit_model) sql += " AND u.model = :model";
  if (filter.since_utc) sql += " AND r.start_utc >= :since";
  if (filter.station) sql += " AND s.name = :station";
  if (filter.procedure) sql += " AND p.name = :procedure";
  if (filter.socket) sql += " AND r.socket = :socket";
  sql += " ORDER BY r.start_utc, r.id, m.id";
  Lease q(impl_->cached(sql));
  auto bind_named = [&](const char* name, const std::string& value) {
    q->bind(q->parameter_index(name), value);
  };
  bind_named(":name", filter.measurement);
  if (filter.step) bind_named(":step", *filter.step);
  if (filter.unit_model) bind_named(":model", *filter.unit_model);
  if (filter.since_utc) bind_named(":since", normalize_utc(*filter.since_utc));
  if (filter.station) bind_named(":station", *filter.station);
  if (filter.procedure) bind_named(":procedure", *filter.procedure);
  if (filter.socket) bind_named(":socket", *filter.socket);
  std::vector<TrendPoint> points;
  while (q->step()) {
    TrendPoint p;
    p.time_utc = q->get_text(0);
    p.run = q->get_text(1);
    p.station_run_id = q->get_int64(2);
    p.station = q->get_text(3);
    p.unit_serial = q->get_text(4);
    p.unit_model = q->get_text(5);
    p.step = q->get_text(6);
    p.value = q->get_double(7);
    p.unit = q->get_text(8);
    p.low = q->get_optional_double(9);
    p.high = q->get_optional_double(10);
    p.verdict = parse_verdict(q->get_text(11));
    p.socket = q->get_text(12);
    points.push_back(std::move(p));
  }
  return points;
}

std::vector<std::string> ResultsStore::measurement_names() const {
  Lease q(impl_->cached("SELECT DISTINCT name FROM measurements ORDER BY name"));
  std::vector<std::string> names;
  while (q->step()) names.push_back(q->get_text(0));
  return names;
}

}  // namespace hilt::db
