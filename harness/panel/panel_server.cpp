#include "harness/panel/panel_server.hpp"

#include <atomic>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <iostream>
#include <list>

#include "core/version.hpp"
#include "harness/panel/api.hpp"
#include "harness/panel/assets.hpp"

namespace hilt::panel {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using asio::use_awaitable;

namespace {

constexpr std::size_t kHeaderLimit = 8 * 1024;
constexpr std::size_t kBodyLimit = 16 * 1024;
constexpr std::size_t kTargetLimit = 2048;
constexpr auto kIdleTimeout = std::chrono::seconds(30);
constexpr const char* kClientCookie = "hilt_client";
constexpr const char* kTokenCookie = "hilt_token";

// The page: its own script and style only, WebSocket to itself, no frames.
constexpr const char* kPageCsp =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; "
    "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

// Beast 1.74's string_view is Boost's.
std::string_view sv(beast::string_view s) { return {s.data(), s.size()}; }

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

Response plain(const Request& req, http::status status, const std::string& text) {
  Response res{status, req.version()};
  res.set(http::field::content_type, "text/plain; charset=utf-8");
  res.body() = text + "\n";
  return res;
}

}  // namespace

// One browser's WebSocket: the newest state waits in `pending` (older ones are dropped, so a slow
// viewer never holds the others back nor grows a queue); `wake` is cancelled when one arrives.
struct WsPeer {
  explicit WsPeer(websocket::stream<beast::tcp_stream> s)
      : ws(std::move(s)), wake(ws.get_executor()) {}
  websocket::stream<beast::tcp_stream> ws;
  asio::steady_timer wake;
  std::shared_ptr<const std::string> pending;
  bool closed = false;
};

struct PanelServer::Impl {
  Impl(PanelSetup setup, ServerOptions opts)
      : options(std::move(opts)),
        stop_signal(setup.stop_signal),
        panel(std::move(setup), [this](bool urgent) { changed(urgent); }),
        api(panel, control, options.access.token.has_value()),
        acceptor(io),
        push_wake(io),
        push_delay(io),
        signal_poll(io) {
    boost::system::error_code ec;
    const asio::ip::address address = asio::ip::make_address(options.bind_address, ec);
    if (ec) throw InputError("--bind " + options.bind_address + ": not an IP address");
    const tcp::endpoint endpoint(address, options.port);
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) acceptor.bind(endpoint, ec);
    if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
    if (ec)
      throw InputError("--bind " + options.bind_address + ":" + std::to_string(options.port) +
                       ": cannot listen: " + ec.message());
  }

  // The run's thread calls changed() until it ends: it ends first.
  ~Impl() { panel.stop(); }

  // ---- pushing the state ----
  // From any thread (the engine's): something the page shows changed.
  void changed(bool urgent) {
    dirty = true;
    if (urgent) this->urgent = true;
    if (!wake_posted.exchange(true))
      asio::post(io, [this] {
        wake_posted = false;
        push_wake.cancel();
        if (this->urgent) push_delay.cancel();
      });
  }

  asio::awaitable<void> pusher() {
    auto last = std::chrono::steady_clock::now() - std::chrono::hours(1);
    const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(options.push_interval_s));
    boost::system::error_code ec;
    while (!stopping) {
      if (!dirty) {
        push_wake.expires_at(std::chrono::steady_clock::time_point::max());
        co_await push_wake.async_wait(asio::redirect_error(use_awaitable, ec));
        continue;
      }
      if (!urgent && std::chrono::steady_clock::now() < last + interval) {
        push_delay.expires_at(last + interval);
        co_await push_delay.async_wait(asio::redirect_error(use_awaitable, ec));
      }
      dirty = false;
      urgent = false;
      last = std::chrono::steady_clock::now();
      try {
        publish();
      } catch (const std::exception& e) {  // the database is busy or gone: say so, try again
        std::cerr << "hilt serve: the state could not be sent: " << e.what() << '\n';
        dirty = true;
      }
    }
  }

  std::shared_ptr<const std::string> state_message(bool push = false) {
    nlohmann::json state = api.state(++seq, push);
    state["type"] = "state";
    return std::make_shared<const std::string>(
        state.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }

  void publish() {
    if (peers.empty()) return;
    const auto message = state_message(true);
    for (auto it = peers.begin(); it != peers.end();) {
      std::shared_ptr<WsPeer> peer = it->lock();
      if (!peer || peer->closed) {
        it = peers.erase(it);
        continue;
      }
      peer->pending = message;
      peer->wake.cancel();
      ++it;
    }
  }

  // ---- connections ----
  asio::awaitable<void> accept_loop() {
    while (!stopping) {
      boost::system::error_code ec;
      tcp::socket socket = co_await acceptor.async_accept(asio::redirect_error(use_awaitable, ec));
      if (ec) {
        if (stopping) co_return;
        continue;
      }
      if (connections >= options.max_connections) continue;  // closed by the destructor
      asio::co_spawn(io, http_session(std::move(socket)), asio::detached);
    }
  }

  asio::awaitable<void> http_session(tcp::socket socket) {
    ++connections;
    struct Count {
      std::size_t& n;
      ~Count() { --n; }
    } count{connections};
    boost::system::error_code ec;
    const tcp::endpoint remote = socket.remote_endpoint(ec);
    const std::string address =
        ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
    beast::tcp_stream stream(std::move(socket));
    beast::flat_buffer buffer;
    while (!stopping) {
      http::request_parser<http::string_body> parser;
      parser.header_limit(kHeaderLimit);
      parser.body_limit(kBodyLimit);
      stream.expires_after(kIdleTimeout);
      co_await http::async_read(stream, buffer, parser, asio::redirect_error(use_awaitable, ec));
      if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
          ec == asio::error::operation_aborted || ec == asio::error::connection_reset)
        break;
      if (ec) {
        // Oversized or malformed: say so and close (the rest of the request is not read).
        const http::status status = ec == http::error::body_limit ? http::status::payload_too_large
                                    : ec == http::error::header_limit
                                        ? http::status::request_header_fields_too_large
                                        : http::status::bad_request;
        Request none;
        Response res = plain(none, status,
                             status == http::status::payload_too_large
                                 ? "request body over " + std::to_string(kBodyLimit) + " bytes"
                             : status == http::status::request_header_fields_too_large
                                 ? "request headers over " + std::to_string(kHeaderLimit) + " bytes"
                                 : "malformed HTTP request: " + ec.message());
        res.keep_alive(false);
        res.prepare_payload();
        co_await http::async_write(stream, res, asio::redirect_error(use_awaitable, ec));
        break;
      }
      Request req = parser.release();
      if (websocket::is_upgrade(req)) {
        std::optional<Response> refusal = check_access(req, true);
        if (!refusal && req.target() != "/ws")
          refusal = plain(req, http::status::not_found, "the WebSocket is at /ws");
        const std::optional<std::string> id =
            cookie_value(sv(req[http::field::cookie]), kClientCookie);
        if (!refusal && (!id || !control.find(*id)))
          refusal = plain(req, http::status::forbidden, "open the panel's page first");
        if (refusal) {
          refusal->keep_alive(false);
          refusal->prepare_payload();
          co_await http::async_write(stream, *refusal, asio::redirect_error(use_awaitable, ec));
          break;
        }
        stream.expires_never();
        co_await ws_session(websocket::stream<beast::tcp_stream>(std::move(stream)),
                            std::move(req));
        co_return;
      }
      Response res = respond(req, address);
      res.set(http::field::server, std::string("hilt/") + kVersion);
      res.set("X-Content-Type-Options", "nosniff");
      res.set("X-Frame-Options", "DENY");
      res.set("Referrer-Policy", "no-referrer");
      res.keep_alive(req.keep_alive());
      if (req.method() == http::verb::head) {
        res.content_length(res.body().size());
        res.body().clear();
      } else {
        res.prepare_payload();
      }
      co_await http::async_write(stream, res, asio::redirect_error(use_awaitable, ec));
      if (ec || !res.keep_alive()) break;
    }
    stream.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  // nullopt: allowed. Host on everything, the token beyond loopback, Origin on a WebSocket and a
  // POST (a browser always sends it there; scripts send none).
  std::optional<Response> check_access(const Request& req, bool websocket) {
    const std::string host(sv(req[http::field::host]));
    if (!host_allowed(host, options.access))
      return plain(req, http::status::misdirected_request,
                   "Host '" + host + "' is not this panel (use its address or localhost)");
    if (options.access.token) {
      const std::optional<std::string> cookie =
          cookie_value(sv(req[http::field::cookie]), kTokenCookie);
      const std::string bearer(req[http::field::authorization]);
      const bool ok = (cookie && constant_time_equal(*cookie, *options.access.token)) ||
                      (bearer.size() > 7 && bearer.substr(0, 7) == "Bearer " &&
                       constant_time_equal(bearer.substr(7), *options.access.token));
      if (!ok)
        return plain(req, http::status::unauthorized,
                     "the access token is required: open the URL `hilt serve` printed (the token "
                     "is in the .panel-token file beside the database)");
    }
    const auto origin = req.find(http::field::origin);
    if ((websocket || req.method() == http::verb::post) && origin != req.end() &&
        !origin_allowed(sv(origin->value()), host))
      return plain(req, http::status::forbidden,
                   "Origin '" + std::string(origin->value()) + "' is not this panel");
    if (websocket && origin == req.end())
      return plain(req, http::status::forbidden, "a WebSocket needs an Origin");
    return std::nullopt;
  }

  Response respond(const Request& req, const std::string& address) {
    const std::string target(req.target());
    if (target.size() > kTargetLimit)
      return plain(req, http::status::uri_too_long,
                   "URL over " + std::to_string(kTargetLimit) + " characters");
    const auto qmark = target.find('?');
    const std::string path = target.substr(0, qmark);
    const std::string query = qmark == std::string::npos ? "" : target.substr(qmark + 1);

    // The printed URL carries the token once: it becomes a cookie and leaves the address bar.
    if (options.access.token && path == "/" && req.method() == http::verb::get &&
        host_allowed(sv(req[http::field::host]), options.access)) {
      std::optional<std::string> token;
      try {
        token = query_value(query, "token");
      } catch (const InputError&) {
      }
      if (token && constant_time_equal(*token, *options.access.token)) {
        Response res = plain(req, http::status::see_other, "continue at /");
        res.set(http::field::location, "/");
        res.set(http::field::set_cookie,
                std::string(kTokenCookie) + "=" + *token + "; Path=/; HttpOnly; SameSite=Strict");
        return res;
      }
    }
    if (std::optional<Response> refusal = check_access(req, false)) return *refusal;

    bool created = false;
    Client& client = control.client(cookie_value(sv(req[http::field::cookie]), kClientCookie),
                                    address, &created);
    Response res =
        Api::handles(path) ? api_response(req, path, query, client) : asset_response(req, path);
    if (created)
      res.set(http::field::set_cookie,
              std::string(kClientCookie) + "=" + client.id + "; Path=/; HttpOnly; SameSite=Strict");
    return res;
  }

  Response api_response(const Request& req, const std::string& path, const std::string& query,
                        Client& client) {
    ApiRequest a;
    a.method = std::string(req.method_string());
    a.path = path;
    a.query = query;
    a.body = req.body();
    a.content_type = std::string(req[http::field::content_type]);
    a.csrf = std::string(req["X-Hilt-CSRF"]);
    a.client = &client;
    const ApiReply reply = api.handle(a);
    Response res{static_cast<http::status>(reply.status), req.version()};
    res.set(http::field::content_type, reply.content_type);
    res.set(http::field::cache_control, "no-store");
    for (const auto& [name, value] : reply.headers) res.set(name, value);
    res.body() = reply.body;
    if (a.method == "POST") changed(true);  // control, a start or an answer: show it everywhere
    return res;
  }

  Response asset_response(const Request& req, const std::string& path) {
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return plain(req, http::status::method_not_allowed, "the page's files are read with GET");
    const Asset* asset = find_asset(path);
    if (!asset) return plain(req, http::status::not_found, "no such page: " + path);
    Response res{http::status::ok, req.version()};
    res.set(http::field::content_type, std::string(asset->content_type));
    res.set(http::field::cache_control, "no-cache");
    res.set("Content-Security-Policy", kPageCsp);
    res.body() = std::string(asset->body);
    return res;
  }

  asio::awaitable<void> ws_session(websocket::stream<beast::tcp_stream> ws, Request req) {
    auto peer = std::make_shared<WsPeer>(std::move(ws));
    // Pings keep a viewer that only listens (a browser sends nothing) connected: without them the
    // suggested server timeouts close it after 300 s without a byte from it (measured by
    // bench/serve_soak.py: 10 viewers dropped 5 minutes in). A peer that answers no ping within
    // the idle timeout is gone.
    websocket::stream_base::timeout timeouts =
        websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.keep_alive_pings = true;
    peer->ws.set_option(timeouts);
    peer->ws.read_message_max(4096);
    boost::system::error_code ec;
    co_await peer->ws.async_accept(req, asio::redirect_error(use_awaitable, ec));
    if (ec) co_return;
    peers.push_back(peer);
    peer->pending = state_message();  // the page is whole at once, then follows the pushes
    asio::co_spawn(io, ws_reader(peer), asio::detached);
    while (!peer->closed && !stopping) {
      if (!peer->pending) {
        peer->wake.expires_at(std::chrono::steady_clock::time_point::max());
        co_await peer->wake.async_wait(asio::redirect_error(use_awaitable, ec));
        continue;
      }
      const std::shared_ptr<const std::string> message = std::move(peer->pending);
      peer->pending.reset();
      peer->ws.text(true);
      co_await peer->ws.async_write(asio::buffer(*message),
                                    asio::redirect_error(use_awaitable, ec));
      if (ec) break;
    }
    peer->closed = true;
    if (peer->ws.is_open())
      co_await peer->ws.async_close(websocket::close_code::going_away,
                                    asio::redirect_error(use_awaitable, ec));
  }

  // The page sends nothing that matters; reading is how a close or a dead peer is seen.
  asio::awaitable<void> ws_reader(std::shared_ptr<WsPeer> peer) {
    beast::flat_buffer buffer;
    boost::system::error_code ec;
    while (!peer->closed) {
      co_await peer->ws.async_read(buffer, asio::redirect_error(use_awaitable, ec));
      if (ec) break;
      buffer.consume(buffer.size());
    }
    peer->closed = true;
    peer->wake.cancel();
  }

  // A stop signal: the run (which sees it too) ends safely, then the server stops.
  asio::awaitable<void> watch_signal() {
    boost::system::error_code ec;
    while (!stopping) {
      signal_poll.expires_after(std::chrono::milliseconds(100));
      co_await signal_poll.async_wait(asio::redirect_error(use_awaitable, ec));
      if (stop_signal && stop_signal->load() != 0 && !panel.running()) {
        std::cerr << "hilt serve: stopping (signal " << stop_signal->load() << ")\n";
        shutdown();
      }
    }
  }

  void shutdown() {
    stopping = true;
    boost::system::error_code ec;
    acceptor.close(ec);
    push_wake.cancel();
    push_delay.cancel();
    signal_poll.cancel();
    for (auto& weak : peers)
      if (auto peer = weak.lock()) {
        peer->closed = true;
        peer->wake.cancel();
        beast::get_lowest_layer(peer->ws).cancel();
      }
    io.stop();
  }

  ServerOptions options;
  const std::atomic<int>* stop_signal = nullptr;
  asio::io_context io;
  Control control;
  StationPanel panel;
  Api api;
  tcp::acceptor acceptor;
  asio::steady_timer push_wake, push_delay, signal_poll;
  std::atomic<bool> dirty{false}, urgent{false}, wake_posted{false};
  std::list<std::weak_ptr<WsPeer>> peers;
  std::size_t connections = 0;
  std::uint64_t seq = 0;
  bool stopping = false;
};

PanelServer::PanelServer(PanelSetup setup, ServerOptions options)
    : impl_(std::make_unique<Impl>(std::move(setup), std::move(options))) {}

PanelServer::~PanelServer() = default;

std::uint16_t PanelServer::port() const noexcept { return impl_->acceptor.local_endpoint().port(); }

std::string PanelServer::url() const {
  const asio::ip::address a = impl_->acceptor.local_endpoint().address();
  const std::string host = a.is_v6() ? "[" + a.to_string() + "]" : a.to_string();
  return "http://" + host + ":" + std::to_string(port()) + "/";
}

void PanelServer::run() {
  asio::co_spawn(impl_->io, impl_->accept_loop(), asio::detached);
  asio::co_spawn(impl_->io, impl_->pusher(), asio::detached);
  asio::co_spawn(impl_->io, impl_->watch_signal(), asio::detached);
  impl_->io.run();
}

void PanelServer::stop() {
  asio::post(impl_->io, [this] { impl_->shutdown(); });
}

bool is_loopback_address(const std::string& address) {
  if (address == "localhost") return true;
  boost::system::error_code ec;
  const asio::ip::address a = asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

}  // namespace hilt::panel
