#pragma once
// The panel's JSON API (/api/..., docs/panel.md) and the run pages it links (/runs/N/report), as
// plain requests and replies: the server (panel_server.cpp) does the HTTP, the access checks and
// the cookies; this does what the request asks, over the StationPanel and the Control.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "harness/panel/control.hpp"
#include "harness/panel/station_panel.hpp"

namespace hilt::panel {

struct ApiRequest {
  std::string method;  // "GET", "POST"
  std::string path;    // without the query
  std::string query;   // after '?', undecoded
  std::string body;
  std::string content_type;
  std::string csrf;  // the X-Hilt-CSRF header
  Client* client = nullptr;
};

struct ApiReply {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

class Api {
 public:
  Api(StationPanel& panel, Control& control, bool token_required)
      : panel_(panel), control_(control), token_required_(token_required) {}

  // Whether `path` is this API's (else: an asset).
  static bool handles(std::string_view path);
  ApiReply handle(const ApiRequest& request);

  // The state every browser is pushed: { seq, event_ms, running, run, sockets, control, fleet }
  // (docs/panel.md).
  // push: event_ms is the oldest change since the last push (else the newest change).
  nlohmann::json state(std::uint64_t seq, bool push = false);

 private:
  ApiReply get(const ApiRequest& request);
  ApiReply post(const ApiRequest& request);
  ApiReply history(const ApiRequest& request, bool as_csv);
  ApiReply report(db::RunId run);

  StationPanel& panel_;
  Control& control_;
  bool token_required_;
};

// {"error": message[, "field": field]} with the status.
ApiReply error_reply(int status, const std::string& message, const std::string& field = {});

}  // namespace hilt::panel
