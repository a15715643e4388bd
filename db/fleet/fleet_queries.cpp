#include "db/fleet/fleet_queries.hpp"

#include "db/utc_time.hpp"

namespace hilt::fleet {
namespace {

// Times as the station's database writes them: ISO-8601 UTC with milliseconds.
std::string utc_text(const char* column) {
  return std::string("to_char(") + column +
         " AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')";
}

// Appends " AND condition" with every '$' in it standing for `value`, the next parameter.
void add_condition(std::string& sql, pg::Params& params, std::string_view condition,
                   std::string value) {
  params.emplace_back(std::move(value));
  const std::string number = "$" + std::to_string(params.size());
  sql += " AND ";
  for (const char c : condition) c == '$' ? sql += number : sql += c;
}

}  // namespace

std::vector<FleetRunSummary> fleet_history(pg::Connection& connection,
                                           const FleetHistoryFilter& filter) {
  std::string sql =
      "SELECT r.station_run_id, " + utc_text("r.start_utc") + ", " + utc_text("r.end_utc") +
      ", r.unit_serial, r.unit_model, r.station_name, p.name, p.version, "
      "r.operator, r.status, r.reason, r.pass_count, r.fail_count, r.none_count, "
      "r.uuid, r.station_uuid, " +
      utc_text("r.start_at") + ", " + utc_text("r.received_at") +
      ", r.clock_offset_s, r.marginal_count, COALESCE(r.batch_uuid::text, ''), r.socket "
      "FROM hilt.runs r JOIN hilt.procedures p ON "
      "p.id = r.procedure_id WHERE true";
  pg::Params params;
  if (filter.station)
    add_condition(sql, params, "(r.station_name = $ OR r.station_uuid::text = lower($))",
                  *filter.station);
  if (filter.unit_serial) add_condition(sql, params, "r.unit_serial = $", *filter.unit_serial);
  if (filter.status)
    add_condition(sql, params, "r.status = $", std::string(hilt::to_string(*filter.status)));
  if (filter.since_utc)
    add_condition(sql, params, "r.start_at >= ($::timestamp AT TIME ZONE 'UTC')",
                  db::normalize_utc(*filter.since_utc));
  if (filter.marginal_only) sql += " AND r.status = 'passed' AND r.marginal_count > 0";
  if (filter.batch_uuid)  // the whole UUID or its start, as history shows it
    add_condition(sql, params, "r.batch_uuid::text LIKE lower($) || '%'", *filter.batch_uuid);
  sql += " ORDER BY r.start_at DESC, r.uuid DESC";
  if (filter.limit > 0) sql += " LIMIT " + std::to_string(filter.limit);
  const pg::Result rows = connection.exec(sql, params, "reading the runs");
  std::vector<FleetRunSummary> runs;
  runs.reserve(static_cast<std::size_t>(rows.rows()));
  for (int i = 0; i < rows.rows(); ++i) {
    FleetRunSummary run;
    db::RunSummary& s = run.summary;
    s.id = rows.get_int64(i, 0);
    s.start_utc = rows.get_text(i, 1);
    s.end_utc = rows.get_text(i, 2);
    s.unit_serial = rows.get_text(i, 3);
    s.unit_model = rows.get_text(i, 4);
    s.station_name = rows.get_text(i, 5);
    s.procedure_name = rows.get_text(i, 6);
    s.procedure_version = rows.get_text(i, 7);
    s.operator_name = rows.get_text(i, 8);
    s.status = hilt::parse_run_status(rows.text(i, 9));
    s.reason = rows.get_text(i, 10);
    s.pass_count = static_cast<int>(rows.get_int64(i, 11));
    s.fail_count = static_cast<int>(rows.get_int64(i, 12));
    s.none_count = static_cast<int>(rows.get_int64(i, 13));
    run.uuid = rows.get_text(i, 14);
    run.station_uuid = rows.get_text(i, 15);
    run.start_at = rows.get_text(i, 16);
    run.received_at = rows.get_text(i, 17);
    run.clock_offset_s = rows.get_double(i, 18);
    s.marginal_count = static_cast<int>(rows.get_int64(i, 19));
    s.batch_uuid = rows.get_text(i, 20);
    s.socket = rows.get_text(i, 21);
    runs.push_back(std::move(run));
  }
  return runs;
}

std::vector<db::TrendPoint> fleet_trend_points(pg::Connection& connection,
                                               const db::TrendFilter& filter) {
  // One index-only range scan of measurements_trend, in its order (no join, no sort when the step
  // is given); the start comes as Unix milliseconds (date_part is float8, cheaper than numeric
  // extract or to_char on the server) and is formatted here.
  std::string sql =
      "SELECT (date_part('epoch', m.start_at) * 1000)::bigint, m.run_uuid, m.station_run_id, "
      "m.station_name, m.unit_serial, m.unit_model, m.step_name, m.value, m.unit, m.low_limit, "
      "m.high_limit, m.verdict" +
      std::string(filter.with_sockets || filter.socket
                      ? ", (SELECT socket FROM hilt.runs r WHERE r.uuid = m.run_uuid)"
                      : "") +
      " FROM hilt.measurements m WHERE m.name = $1 AND m.value IS NOT NULL";
  pg::Params params{filter.measurement};
  if (filter.step) add_condition(sql, params, "m.step_name = $", *filter.step);
  if (filter.unit_model) add_condition(sql, params, "m.unit_model = $", *filter.unit_model);
  if (filter.since_utc)
    add_condition(sql, params, "m.start_at >= ($::timestamp AT TIME ZONE 'UTC')",
                  db::normalize_utc(*filter.since_utc));
  if (filter.station)
    add_condition(sql, params,
                  "(m.station_name = $ OR m.run_uuid IN (SELECT uuid FROM hilt.runs WHERE "
                  "station_uuid::text = lower($)))",
                  *filter.station);
  if (filter.procedure)
    add_condition(sql, params,
                  "m.run_uuid IN (SELECT r.uuid FROM hilt.runs r JOIN hilt.procedures p ON "
                  "p.id = r.procedure_id WHERE p.name = $)",
                  *filter.procedure);
  if (filter.socket)
    add_condition(sql, params, "m.run_uuid IN (SELECT uuid FROM hilt.runs WHERE socket = $)",
                  *filter.socket);
  sql += " ORDER BY m.start_at, m.run_uuid, m.local_id";
  // Without a step, the points of several steps are sorted: in memory (the default 4 MB spills).
  pg::Transaction transaction(connection);
  connection.exec("SET LOCAL work_mem = '64MB'", {}, "reading the trend");
  const pg::Result rows = connection.exec(sql, params, "reading the trend");
  transaction.commit();
  std::vector<db::TrendPoint> points;
  points.reserve(static_cast<std::size_t>(rows.rows()));
  for (int i = 0; i < rows.rows(); ++i) {
    db::TrendPoint p;
    p.time_utc = db::utc_text_from_unix_ms(rows.get_int64(i, 0));
    p.run = rows.get_text(i, 1);
    p.station_run_id = rows.get_int64(i, 2);
    p.station = rows.get_text(i, 3);
    p.unit_serial = rows.get_text(i, 4);
    p.unit_model = rows.get_text(i, 5);
    p.step = rows.get_text(i, 6);
    p.value = rows.get_double(i, 7);
    p.unit = rows.get_text(i, 8);
    p.low = rows.get_optional_double(i, 9);
    p.high = rows.get_optional_double(i, 10);
    p.verdict = hilt::parse_verdict(rows.text(i, 11));
    if (filter.with_sockets || filter.socket) p.socket = rows.get_text(i, 12);
    points.push_back(std::move(p));
  }
  return points;
}

std::vector<std::string> fleet_measurement_names(pg::Connection& connection) {
  const pg::Result rows = connection.exec(
      "SELECT DISTINCT name FROM hilt.measurements ORDER BY name", {}, "reading the names");
  std::vector<std::string> names;
  for (int i = 0; i < rows.rows(); ++i) names.push_back(rows.get_text(i, 0));
  return names;
}

}  // namespace hilt::fleet
