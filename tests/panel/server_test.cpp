// The panel's HTTP and WebSocket server over real loopback sockets (a Beast client): the access
// checks every request passes, the size limits, the WebSocket's first state.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <thread>

#include "harness/panel/panel_server.hpp"
#include "tests/support/temp_dir.hpp"

namespace hilt::panel {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using ::testing::HasSubstr;
using tcp = asio::ip::tcp;

struct Reply {
  int status = 0;
  http::response<http::string_body> message;
  std::string header(http::field f) const { return std::string(message[f]); }
};

class PanelServerTest : public ::testing::Test {
 protected:
  void serve(std::optional<std::string> token = std::nullopt) {
    PanelSetup setup;
    setup.station = station::default_sim_station();
    setup.db_path = dir_.file("hilt.db");
    setup.stop_signal = &no_signal_;
    ServerOptions options;
    options.port = 0;
    options.access.token = token;
    server_ = std::make_unique<PanelServer>(setup, options);
    host_ = "127.0.0.1:" + std::to_string(server_->port());
    thread_ = std::thread([this] { server_->run(); });
  }
  ~PanelServerTest() override {
    if (server_) server_->stop();
    if (thread_.joinable()) thread_.join();
  }

  Reply request(http::verb method, const std::string& target,
                const std::vector<std::pair<std::string, std::string>>& headers = {},
                const std::string& body = {}, bool set_host = true) {
    asio::io_context io;
    beast::tcp_stream stream(io);
    stream.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server_->port()));
    http::request<http::string_body> req{method, target, 11};
    if (set_host) req.set(http::field::host, host_);
    for (const auto& [name, value] : headers) req.set(name, value);
    req.body() = body;
    req.prepare_payload();
    http::write(stream, req);
    beast::flat_buffer buffer;
    Reply reply;
    http::response_parser<http::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    http::read(stream, buffer, parser);
    reply.message = parser.release();
    reply.status = reply.message.result_int();
    return reply;
  }

  // A WebSocket handshake sent as plain HTTP: the status of a refusal.
  int upgrade_status(const std::string& origin, const std::string& cookie) {
    std::vector<std::pair<std::string, std::string>> headers = {
        {"Upgrade", "websocket"},
        {"Connection", "Upgrade"},
        {"Sec-WebSocket-Version", "13"},
        {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}};
    if (!origin.empty()) headers.emplace_back("Origin", origin);
    if (!cookie.empty()) headers.emplace_back("Cookie", cookie);
    return request(http::verb::get, "/ws", headers).status;
  }

  // A WebSocket handshake: the response status (101 when accepted) and the first message.
  std::pair<int, std::string> websocket_first(const std::string& origin,
                                              const std::string& cookie) {
    asio::io_context io;
    websocket::stream<beast::tcp_stream> ws(io);
    beast::get_lowest_layer(ws).connect(
        tcp::endpoint(asio::ip::make_address("127.0.0.1"), server_->port()));
    ws.set_option(websocket::stream_base::decorator([&](websocket::request_type& req) {
      if (!origin.empty()) req.set(http::field::origin, origin);
      if (!cookie.empty()) req.set(http::field::cookie, cookie);
    }));
    websocket::response_type res;
    boost::system::error_code ec;
    ws.handshake(res, host_, "/ws", ec);
    if (ec) return {res.result_int(), ""};
    beast::flat_buffer buffer;
    ws.read(buffer);
    return {101, beast::buffers_to_string(buffer.data())};
  }

  std::string client_cookie() {
    const Reply page = request(http::verb::get, "/");
    const std::string set = page.header(http::field::set_cookie);
    return set.substr(0, set.find(';'));
  }

  testing::TempDir dir_;
  std::atomic<int> no_signal_{0};
  std::unique_ptr<PanelServer> server_;
  std::thread thread_;
  std::string host_;
};

TEST_F(PanelServerTest, ThePageAndItsFilesComeCompiledInWithTheirPolicy) {
  serve();
  EXPECT_EQ(server_->url(), "http://" + host_ + "/");
  const Reply page = request(http::verb::get, "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.header(http::field::content_type), "text/html; charset=utf-8");
  EXPECT_THAT(page.message.body(), HasSubstr("data-testid=\"verdict\""));
  EXPECT_THAT(std::string(page.message["Content-Security-Policy"]), HasSubstr("script-src 'self'"));
  EXPECT_EQ(std::string(page.message["X-Frame-Options"]), "DENY");
  EXPECT_THAT(page.header(http::field::set_cookie), HasSubstr("hilt_client="));
  EXPECT_THAT(page.header(http::field::set_cookie), HasSubstr("HttpOnly; SameSite=Strict"));
  const Reply js = request(http::verb::get, "/panel.js");
  EXPECT_EQ(js.status, 200);
  EXPECT_EQ(js.header(http::field::content_type), "text/javascript; charset=utf-8");
  EXPECT_THAT(js.message.body(), HasSubstr("textContent"));
  EXPECT_EQ(request(http::verb::get, "/panel.css").status, 200);
  EXPECT_EQ(request(http::verb::get, "/../etc/passwd").status, 404);
  EXPECT_EQ(request(http::verb::post, "/", {{"Content-Type", "application/json"}}, "{}").status,
            405);
}

TEST_F(PanelServerTest, AnotherHostNameIsRefused) {
  serve();
  const Reply r = request(http::verb::get, "/", {{"Host", "evil.example:8080"}});
  EXPECT_EQ(r.status, 421);
  EXPECT_THAT(r.message.body(), HasSubstr("evil.example"));
  EXPECT_EQ(request(http::verb::get, "/api/state", {}, {}, /*set_host=*/false).status, 421);
  EXPECT_EQ(request(http::verb::get, "/", {{"Host", "localhost:1"}}).status, 200);
}

TEST_F(PanelServerTest, TheWebSocketNeedsThisOriginAndAClientAndSendsTheStateAtOnce) {
  serve();
  const std::string cookie = client_cookie();
  EXPECT_EQ(upgrade_status("http://evil.example", cookie), 403);
  EXPECT_EQ(upgrade_status("", cookie), 403);
  EXPECT_EQ(upgrade_status("http://" + host_, ""), 403);  // no page loaded first
  const auto [status, first] = websocket_first("http://" + host_, cookie);
  ASSERT_EQ(status, 101);
  const nlohmann::json state = nlohmann::json::parse(first);
  EXPECT_EQ(state["type"], "state");
  EXPECT_TRUE(state["run"].is_null());
  EXPECT_FALSE(state["running"].get<bool>());
  EXPECT_FALSE(state["control"]["held"].get<bool>());
}

TEST_F(PanelServerTest, OversizedRequestsAreRefusedWithTheirLimit) {
  serve();
  const std::string cookie = client_cookie();
  const Reply body =
      request(http::verb::post, "/api/runs",
              {{"Content-Type", "application/json"}, {"Cookie", cookie}}, std::string(20000, 'x'));
  EXPECT_EQ(body.status, 413);
  EXPECT_THAT(body.message.body(), HasSubstr("16384 bytes"));
  EXPECT_EQ(request(http::verb::get, "/", {{"X-Filler", std::string(9000, 'y')}}).status, 431);
  EXPECT_EQ(request(http::verb::get, "/api/history?unit=" + std::string(2100, 'S')).status, 414);
  // A POST from a foreign page (its Origin) is refused before anything else is looked at.
  EXPECT_EQ(request(http::verb::post, "/api/control",
                    {{"Content-Type", "application/json"},
                     {"Cookie", cookie},
                     {"Origin", "http://evil.example"}},
                    R"({"action":"take"})")
                .status,
            403);
}

TEST_F(PanelServerTest, WithATokenEveryRequestAndTheWebSocketNeedIt) {
  const std::string token(48, 'a');
  serve(token);
  for (const char* path : {"/", "/panel.js", "/api/state", "/api/session", "/runs/1/report"})
    EXPECT_EQ(request(http::verb::get, path).status, 401) << path;
  EXPECT_EQ(request(http::verb::get, "/?token=" + std::string(48, 'b')).status, 401);
  EXPECT_EQ(request(http::verb::get, "/?token=" + token, {{"Host", "evil.example"}}).status, 421);
  const Reply enter = request(http::verb::get, "/?token=" + token);
  EXPECT_EQ(enter.status, 303);
  EXPECT_EQ(enter.header(http::field::location), "/");
  EXPECT_THAT(enter.header(http::field::set_cookie), HasSubstr("hilt_token=" + token));
  const std::string token_cookie = "hilt_token=" + token;
  const Reply page = request(http::verb::get, "/", {{"Cookie", token_cookie}});
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(request(http::verb::get, "/api/state", {{"Authorization", "Bearer " + token}}).status,
            200);
  const std::string set = page.header(http::field::set_cookie);
  const std::string both = token_cookie + "; " + set.substr(0, set.find(';'));
  EXPECT_EQ(upgrade_status("http://" + host_, set.substr(0, set.find(';'))), 401);
  EXPECT_EQ(websocket_first("http://" + host_, both).first, 101);
}

}  // namespace
}  // namespace hilt::panel
