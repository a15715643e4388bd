// hilt serve [--station FILE] [--db FILE] [--bind 127.0.0.1:8080] [--sim-units N] [--sim-...]: the
// operator's panel of one station (docs/panel.md), of each of its sockets on a station of several
// (docs/batch.md). Runs started there go through the same run engine as `hilt run`: recorded,
// reported and safe-stopped the same way.
#include <iostream>

#include "core/error.hpp"
#include "core/stop_signals.hpp"
#include "harness/cli/command.hpp"
#include "harness/cli/sim_options.hpp"
#include "harness/cli/terminal/defaults.hpp"
#include "harness/panel/panel_server.hpp"
#include "harness/report/report.hpp"
#include "harness/run/batch_rigs.hpp"

namespace hilt::cli {
namespace {

// "127.0.0.1:8080", "0.0.0.0:80", "[::1]:8080", or a port alone (on 127.0.0.1).
std::pair<std::string, std::uint16_t> parse_bind(const std::string& text) {
  std::string host = "127.0.0.1";
  std::string port = text;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
      host = host.substr(1, host.size() - 2);
  }
  if (host == "localhost") host = "127.0.0.1";
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    throw InputError("--bind " + text + ": expected ADDRESS:PORT (e.g. 127.0.0.1:8080)");
  return {host, static_cast<std::uint16_t>(std::stoi(port))};
}

struct ServeOptions {
  std::string station;
  std::string db;
  std::string bind = "127.0.0.1:8080";
  std::vector<std::string> hosts;
  SimOptionLists sim;
  int sim_units = 0;
  double sim_time_scale = 0.0;
  bool require_token = false;
};

panel::PanelSetup panel_setup(const ServeOptions& o, const ScopedStopSignals& signals) {
  panel::PanelSetup setup;
  if (!o.station.empty()) setup.station_file = o.station;
  // The station as a run sees it: --sim-units' sockets A, B, ... on the simulated one.
  run::RunRequest sockets;
  sockets.station_file = setup.station_file;
  sockets.sim_units = o.sim_units;
  setup.station = run::request_station(sockets);
  setup.sim_units = o.sim_units;
  setup.db_path = terminal::resolve_database_path(o.db.empty() ? std::nullopt
                                                               : std::optional<std::string>(o.db));
  const std::vector<sim::SimOptions> units = simulated_units(o.sim);
  setup.sim = units.front();
  if (units.size() > 1) setup.sim_sockets = units;
  setup.sim_time_scale = o.sim_time_scale;
  setup.report_writer = report::write_end_of_run_report;
  setup.stop_signal = &signals.received();
  setup.fleet =
      terminal::resolve_fleet_target(std::nullopt, setup.station.fleet_url, setup.station.source);
  return setup;
}

// The panel's URL and where its access token is, on stdout (the token itself once, when new).
void announce(const panel::PanelServer& server, const panel::ServerOptions& options,
              const std::optional<panel::TokenFile>& token, const std::filesystem::path& token_path,
              const std::string& station_id, const std::string& db_path) {
  std::string url = server.url();
  if (options.bind_address == "0.0.0.0" || options.bind_address == "::")
    std::cerr << "hilt serve: listening on every address; browsers use this machine's address "
                 "in place of "
              << options.bind_address << '\n';
  if (token && token->created) {
    std::cout << "hilt serve: a new access token was written to " << token_path.string()
              << " (mode 0600); it is printed this once:\n";
    url += "?token=" + token->token;
  } else if (token) {
    std::cout << "hilt serve: the access token is in " << token_path.string()
              << ": open the URL with ?token=<it> once\n";
  }
  std::cout << "hilt serve: station " << station_id << ", database " << db_path << '\n'
            << url << std::endl;
}

int serve(const ServeOptions& o) {
  // Signals from the first moment: a run on is aborted safely, then the server stops.
  ScopedStopSignals signals;
  panel::PanelSetup setup = panel_setup(o, signals);
  panel::ServerOptions options;
  std::tie(options.bind_address, options.port) = parse_bind(o.bind);
  for (const std::string& h : o.hosts) options.access.allowed_hosts.push_back(panel::host_of(h));
  std::optional<panel::TokenFile> token;
  const std::filesystem::path token_path = panel::token_path_for(setup.db_path);
  if (o.require_token || !panel::is_loopback_address(options.bind_address)) {
    token = panel::load_or_create_token(token_path);
    options.access.token = token->token;
  }
  const std::string station_id = setup.station.id;
  const std::string db_path = setup.db_path.string();
  std::optional<panel::PanelServer> server;
  try {
    server.emplace(std::move(setup), options);
  } catch (...) {
    // A token nobody was shown would never be printed again.
    if (token && token->created) std::filesystem::remove(token_path);
    throw;
  }
  announce(*server, options, token, token_path, station_id, db_path);
  server->run();
  return terminal::kExitOk;
}

Action setup(CLI::App& sub) {
  auto o = std::make_shared<ServeOptions>();
  sub.add_option("--station", o->station,
                 "station file (turntable, unit link, site, limits, procedures); default: the "
                 "built-in in-process simulated rig");
  sub.add_option("--db", o->db, terminal::kDbOptionHelp);
  sub.add_option("--bind", o->bind,
                 "ADDRESS:PORT to serve on (default 127.0.0.1:8080; port 0: any free port). Any "
                 "address but loopback requires the access token");
  sub.add_option("--allow-host", o->hosts,
                 "a host name browsers may use for this panel besides its IP addresses and "
                 "localhost (repeatable)");
  sub.add_flag("--require-token", o->require_token,
               "require the access token on loopback too (always required on other addresses)");
  sub.add_option("--sim-units", o->sim_units,
                 "simulated rig: this many units on the table, sockets A, B, ... (one serial "
                 "field each; one run each, one batch)")
      ->check(CLI::Range(1, 16));
  add_sim_options(sub, o->sim, o->sim_time_scale);
  return [o]() { return serve(*o); };
}

const RegisterCommand kRegister{{"serve",
                                 "serve the station's operator panel: start, watch and abort runs "
                                 "and look up history in a browser (default 127.0.0.1:8080)",
                                 setup}};

}  // namespace
}  // namespace hilt::cli
