// hilt trend MEASUREMENT [--fleet]: one measurement over units in time order, as an individuals
// control chart (mean, +-3 sigma limits, out-of-control points) in text, JSON, SVG or HTML.
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "db/fleet/central_schema.hpp"
#include "db/fleet/fleet_queries.hpp"
#include "db/results_store.hpp"
#include "db/trend.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/cli/trend_rules_text.hpp"
#include "harness/report/trend_chart.hpp"
#include "harness/report/trend_formats.hpp"

namespace hilt::cli {
namespace {

struct TrendOptions {
  db::TrendFilter filter;
  std::optional<std::string> db;
  bool fleet = false;
  std::optional<std::string> fleet_url;
  bool json = false;
  std::optional<std::string> svg;
  std::optional<std::string> html;
  db::ChartOptions chart;
  std::optional<std::size_t> baseline;
  std::optional<std::string> baseline_since;
  std::string rules = "none";
  bool by_socket = false;
};

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text.empty() ? "none" : text;
}

std::string unknown_measurement(const std::string& name, const std::vector<std::string>& names) {
  return "no measurement named '" + name + "' in " +
         "any run; measurements recorded: " + joined(names);
}

// The points of the measurement (with their sockets for --by-socket) and where they come from.
std::pair<std::vector<db::TrendPoint>, std::string> load_points(const TrendOptions& o) {
  if (o.fleet) {
    fleet::pg::Connection connection(terminal::require_fleet_target(o.fleet_url));
    fleet::ensure_central_schema(connection, fleet::SchemaUse::read);
    std::vector<db::TrendPoint> points = fleet::fleet_trend_points(connection, o.filter);
    if (points.empty()) {
      const std::vector<std::string> names = fleet::fleet_measurement_names(connection);
      if (std::find(names.begin(), names.end(), o.filter.measurement) == names.end())
        throw InputError(unknown_measurement(o.filter.measurement, names));
    }
    return {std::move(points), "fleet server " + connection.display()};
  }
  const db::ResultsStore store = db::open_existing(terminal::resolve_database_path(o.db));
  std::vector<db::TrendPoint> points = store.trend_points(o.filter);
  if (points.empty()) {
    const std::vector<std::string> names = store.measurement_names();
    if (std::find(names.begin(), names.end(), o.filter.measurement) == names.end())
      throw InputError(unknown_measurement(o.filter.measurement, names));
  }
  return {std::move(points), "database " + store.path().string()};
}

// One chart per socket of the batches among the points (runs on their own left out), in socket
// order: a socket whose units drift, or shift together, is a fixture's problem.
void write_by_socket(const TrendOptions& o, std::vector<db::TrendPoint> points,
                     const std::string& source) {
  std::map<std::string, std::vector<db::TrendPoint>> by_socket;
  for (db::TrendPoint& p : points)
    if (!p.socket.empty()) by_socket[p.socket].push_back(std::move(p));
  if (by_socket.empty())
    throw InputError("--by-socket: no run of a batch measured " + o.filter.measurement +
                     " (runs on their own have no socket)");
  for (auto& [socket, socket_points] : by_socket) {
    db::TrendFilter filter = o.filter;
    filter.socket = socket;
    const db::Trend trend = db::make_trend(std::move(socket_points), filter, source, o.chart);
    std::cout << "socket " << socket << ":\n";
    report::write_trend_text(std::cout, trend);
    write_trend_rules_text(std::cout, trend);
    std::cout << '\n';
  }
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << text;
  if (!file.flush()) throw Error("cannot write " + path);
  std::cerr << "hilt trend: wrote " << path << '\n';
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<TrendOptions>();
  sub.add_option("MEASUREMENT", o->filter.measurement, "measurement name, e.g. dt_ge_s")
      ->required();
  sub.add_option("--step", o->filter.step,
                 "the step it is taken in, when several steps take it (dt_ge_s: 'estimate "
                 "asynchronies' or 'verify after compensation')");
  sub.add_option("--unit-model", o->filter.unit_model, "only units of this model");
  sub.add_option("--since", o->filter.since_utc, "only runs started at or after this UTC date");
  sub.add_option("--station", o->filter.station,
                 "only runs of this station (name; fleet: or UUID)");
  sub.add_option("--procedure", o->filter.procedure, "only runs of this procedure (name)");
  sub.add_option("--socket", o->filter.socket,
                 "only the units tested in this socket of batches (docs/batch.md)");
  CLI::Option* by_socket = sub.add_flag(
      "--by-socket", o->by_socket,
      "one chart per socket of the batches (text; a socket whose units drift is the fixture's)");
  sub.add_option("--db", o->db, terminal::kDbOptionHelp);
  CLI::Option* fleet =
      sub.add_flag("--fleet", o->fleet, "every station's runs from the central server");
  sub.add_option("--fleet-url", o->fleet_url, "the central server (default $HILT_FLEET_URL)")
      ->needs(fleet);
  sub.add_flag("--json", o->json, "every point with the chart's numbers, for scripts");
  sub.add_option("--baseline", o->baseline,
                 "control limits from the first N points (default: all points)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--baseline-since", o->baseline_since,
                 "control limits from the points at or after this UTC date (with --baseline: "
                 "the first N of them)");
  sub.add_option("--rules", o->rules,
                 "control-chart rules: we (Western Electric 1-4), nelson (Nelson 1-8), none "
                 "(default: only points beyond 3 sigma are flagged)");
  sub.add_flag("--capability", o->chart.capability,
               "Cp/Cpk (moving-range sigma) and Pp/Ppk (overall sigma) of the baseline against "
               "the measurement's limits");
  sub.add_option("--svg", o->svg, "also write the control chart as an SVG file")
      ->excludes(by_socket);
  sub.add_option("--html", o->html, "also write a self-contained HTML page with the chart")
      ->excludes(by_socket);
  by_socket->excludes("--json")->excludes("--socket");
  return [o]() {
    if (o->filter.since_utc) o->filter.since_utc = db::normalize_utc(*o->filter.since_utc);
    o->chart.rules = db::parse_rule_set(o->rules);
    o->chart.baseline_points = o->baseline;
    if (o->baseline_since) o->chart.baseline_since = db::normalize_utc(*o->baseline_since);
    if (o->by_socket) o->filter.with_sockets = true;
    auto [points, source] = load_points(*o);
    if (o->by_socket) {
      write_by_socket(*o, std::move(points), source);
      return terminal::kExitOk;
    }
    const db::Trend trend = db::make_trend(std::move(points), o->filter, source, o->chart);
    if (o->json) {
      report::write_trend_json(std::cout, trend);
    } else {
      report::write_trend_text(std::cout, trend);
      write_trend_rules_text(std::cout, trend);
    }
    if (o->svg) write_file(*o->svg, report::render_trend_svg(trend));
    if (o->html) write_file(*o->html, report::render_trend_html(trend));
    return terminal::kExitOk;
  };
}

const RegisterCommand kRegister{
    {"trend", "one measurement over units in time order, with +-3 sigma control limits", setup}};

}  // namespace
}  // namespace hilt::cli
