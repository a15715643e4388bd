#include "harness/panel/api.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/version.hpp"
#include "harness/panel/access.hpp"
#include "harness/panel/fleet_view.hpp"
#include "harness/panel/run_view.hpp"
#include "harness/report/record_formats.hpp"

namespace hilt::panel {

namespace {

using nlohmann::json;

constexpr std::size_t kDefaultHistoryRows = 100;
constexpr std::size_t kMaxHistoryRows = 1000;

ApiReply json_reply(int status, const json& body) {
  ApiReply r;
  r.status = status;
  // Any text from the database or an operator is data: JSON-escaped here, HTML-escaped by the
  // page (it sets textContent only).
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

// "/runs/12/report" -> 12; 0 when it is not such a path.
db::RunId run_in_path(std::string_view path, std::string_view prefix, std::string_view suffix) {
  if (path.size() <= prefix.size() + suffix.size() || path.substr(0, prefix.size()) != prefix ||
      path.substr(path.size() - suffix.size()) != suffix)
    return 0;
  const std::string_view digits =
      path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.size() > 15 ||
      digits.find_first_not_of("0123456789") != std::string_view::npos)
    return 0;
  return std::stoll(std::string(digits));
}

// Where an operator acts from, as recorded: "127.0.0.1:51234 (panel client 3fa2c1d0e9b7)".
std::string client_label(const Client& client) {
  return client.address + " (panel client " + client.tag + ")";
}

// The operator who acts: the name the page sends (the one at the keyboard), else the run's.
run::Actor actor(const json& body, const Client& client, StationPanel& panel) {
  std::string name;
  if (body.contains("operator") && body["operator"].is_string() &&
      !body["operator"].get<std::string>().empty())
    name = check_operator(body["operator"].get<std::string>());
  if (name.empty()) {
    const json view = panel.run_view();
    name = view.is_object() ? view.value("operator", "") : "";
  }
  return {name, client_label(client)};
}

std::string string_field(const json& body, const char* name) {
  if (!body.contains(name)) return {};
  if (!body[name].is_string()) throw FieldError(name, "expected text");
  return body[name].get<std::string>();
}

// "serials": a list of text, one per socket.
std::vector<std::string> serials_field(const json& body) {
  if (!body.contains("serials")) return {};
  const json& list = body["serials"];
  if (!list.is_array() || list.empty() ||
      !std::all_of(list.begin(), list.end(), [](const json& s) { return s.is_string(); }))
    throw FieldError("serials", "expected a list of serial numbers, one per socket");
  return list.get<std::vector<std::string>>();
}

db::HistoryFilter history_filter(const std::string& query, const station::Station& station) {
  db::HistoryFilter f;
  f.station_name = station.id;
  f.limit = kDefaultHistoryRows;
  if (auto unit = query_value(query, "unit"); unit && !unit->empty())
    f.unit_serial = check_serial(*unit);
  if (auto status = query_value(query, "status"); status && !status->empty())
    f.status = hilt::parse_run_status(*status);
  if (auto since = query_value(query, "since"); since && !since->empty())
    f.since_utc = db::normalize_utc(*since);
  if (auto before = query_value(query, "before"); before && !before->empty())
    f.before_utc = db::normalize_utc(*before);
  if (auto limit = query_value(query, "limit"); limit && !limit->empty()) {
    if (limit->size() > 6 || limit->find_first_not_of("0123456789") != std::string::npos ||
        std::stoul(*limit) == 0 || std::stoul(*limit) > kMaxHistoryRows)
      throw InputError("limit: a number of runs from 1 to " + std::to_string(kMaxHistoryRows));
    f.limit = std::stoul(*limit);
  }
  return f;
}

}  // namespace

ApiReply error_reply(int status, const std::string& message, const std::string& field) {
  json body = {{"error", message}};
  if (!field.empty()) body["field"] = field;
  return json_reply(status, body);
}

bool Api::handles(std::string_view path) {
  return path.substr(0, 5) == "/api/" || path.substr(0, 6) == "/runs/";
}

json Api::state(std::uint64_t seq, bool push) {
  StationPanel::Views views = panel_.views();
  return {{"seq", seq},
          {"event_ms", push ? panel_.take_event_ms() : panel_.event_ms()},
          {"running", panel_.running()},
          {"run", std::move(views.run)},
          {"sockets", std::move(views.sockets)},
          {"control", control_.view()},
          {"fleet", fleet_view(panel_.store(), panel_.fleet())}};
}

ApiReply Api::handle(const ApiRequest& request) {
  try {
    if (request.method == "GET" || request.method == "HEAD") return get(request);
    if (request.method == "POST") return post(request);
    ApiReply r = error_reply(405, request.method + " " + request.path + ": use GET or POST");
    r.headers.emplace_back("Allow", "GET, HEAD, POST");
    return r;
  } catch (const FieldError& e) {
    return error_reply(400, e.message(), e.field());
  } catch (const db::RunNotFound& e) {
    return error_reply(404, e.what());
  } catch (const InputError& e) {
    return error_reply(400, e.what());
  } catch (const Conflict& e) {
    return error_reply(409, e.what());
  } catch (const std::exception& e) {
    return error_reply(500, e.what());
  }
}

ApiReply Api::get(const ApiRequest& request) {
  const std::string& path = request.path;
  if (path == "/api/session") {
    const station::Station& st = panel_.station();
    std::vector<std::string> sockets;
    for (const station::Socket& socket : st.sockets) sockets.push_back(socket.name);
    return json_reply(200, {{"client", request.client->tag},
                            {"csrf", request.client->csrf},
                            {"token_required", token_required_},
                            {"version", std::string(kVersion)},
                            {"station",
                             {{"id", st.id},
                              {"description", st.description},
                              {"procedures", st.procedures.allowed},
                              {"sockets", sockets},
                              {"default_procedure", st.procedures.default_name}}}});
  }
  if (path == "/api/state") return json_reply(200, state(0));
  if (path == "/api/fleet") return json_reply(200, fleet_view(panel_.store(), panel_.fleet()));
  if (path == "/api/history") return history(request, false);
  if (path == "/api/history.csv") return history(request, true);
  if (db::RunId run = run_in_path(path, "/api/runs/", ""); run != 0) {
    // Exactly what `hilt show RUN --json` prints.
    std::ostringstream out;
    report::write_run_json(out, panel_.store().run(run));
    ApiReply r;
    r.body = out.str();
    return r;
  }
  if (db::RunId run = run_in_path(path, "/runs/", "/report"); run != 0) return report(run);
  return error_reply(404, "no such page: " + path);
}

ApiReply Api::post(const ApiRequest& request) {
  // State changes: JSON only (a cross-site form cannot send it), with this client's CSRF token,
  // from the browser in control.
  if (request.content_type.substr(0, 16) != "application/json")
    return error_reply(415, "POST bodies are application/json");
  if (!constant_time_equal(request.csrf, request.client->csrf))
    return error_reply(403, "missing or wrong X-Hilt-CSRF token (reload the page)");
  json body;
  try {
    body = request.body.empty() ? json::object() : json::parse(request.body);
  } catch (const json::exception& e) {
    return error_reply(400, std::string("the request body is not JSON: ") + e.what());
  }
  if (!body.is_object()) return error_reply(400, "the request body is a JSON object");
  Client& client = *request.client;

  if (request.path == "/api/control") {
    const std::string action = string_field(body, "action");
    if (action == "take") {
      if (!control_.take(client))
        return error_reply(409, "another browser controls the station (take over to control it)");
    } else if (action == "takeover") {
      control_.take_over(client);
    } else if (action == "release") {
      control_.release(client);
    } else {
      throw FieldError("action", "one of take, takeover, release");
    }
    return json_reply(200,
                      {{"control", control_.view()}, {"you_control", control_.controls(client)}});
  }
  if (!control_.controls(client))
    return error_reply(403, "this browser is a viewer: take control to start, answer or abort");
  if (request.path == "/api/runs") {
    StartForm form{string_field(body, "serial"), serials_field(body),
                   string_field(body, "operator"), string_field(body, "procedure")};
    if (form.procedure.empty()) form.procedure = panel_.station().procedures.default_name;
    panel_.start(form, {form.operator_name, client_label(client)});
    return json_reply(202, {{"phase", panel_.phase()}});
  }
  if (request.path == "/api/abort") {
    panel_.abort(actor(body, client, panel_));
    return json_reply(202, {{"abort", "requested"}});
  }
  if (request.path == "/api/prompt") {
    if (!body.contains("id") || !body["id"].is_number_integer())
      throw FieldError("id", "the prompt's id");
    const std::string answer = string_field(body, "answer");
    if (answer != "continue" && answer != "abort") throw FieldError("answer", "continue or abort");
    panel_.answer(body["id"].get<std::int64_t>(),
                  answer == "continue" ? procedures::PromptAnswer::kContinue
                                       : procedures::PromptAnswer::kAbort,
                  actor(body, client, panel_));
    return json_reply(200, {{"answer", answer}});
  }
  return error_reply(404, "no such action: POST " + request.path);
}

ApiReply Api::history(const ApiRequest& request, bool as_csv) {
  const db::HistoryFilter f = history_filter(request.query, panel_.station());
  if (as_csv) {
    db::ExportFilter e;
    e.since_utc = f.since_utc;
    e.before_utc = f.before_utc;
    e.unit_serial = f.unit_serial;
    e.status = f.status;
    e.station_name = f.station_name;
    std::ostringstream out;
    report::write_export(out, report::ExportFormat::csv, panel_.store(), e);
    ApiReply r;
    r.content_type = "text/csv; charset=utf-8";
    r.body = out.str();
    r.headers.emplace_back("Content-Disposition",
                           "attachment; filename=\"" + panel_.station().id + "-runs.csv\"");
    return r;
  }
  json runs = json::array();
  panel_.store().for_each_run(f, [&](const db::RunSummary& s) { runs.push_back(history_row(s)); });
  return json_reply(200, {{"runs", std::move(runs)}});
}

ApiReply Api::report(db::RunId run) {
  const db::RunRecord record = panel_.store().run(run);
  // Only a file the database records as this run's report is ever served.
  for (auto it = record.artifacts.rbegin(); it != record.artifacts.rend(); ++it) {
    if (it->artifact.kind != "report") continue;
    std::ifstream in(it->artifact.path, std::ios::binary);
    if (!in) return error_reply(404, "run " + std::to_string(run) + ": its report is not on disk");
    std::ostringstream body;
    body << in.rdbuf();
    ApiReply r;
    r.content_type = "text/html; charset=utf-8";
    r.body = body.str();
    // The report is self-contained: inline styles and data: images, no script, nothing fetched.
    r.headers.emplace_back("Content-Security-Policy",
                           "default-src 'none'; style-src 'unsafe-inline'; img-src data:");
    return r;
  }
  return error_reply(404, "run " + std::to_string(run) + " has no report");
}

}  // namespace hilt::panel
