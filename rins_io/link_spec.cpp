#include "rins_io/link_spec.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>

#include "rins_io/serial_link.hpp"
#include "rins_io/tcp_link.hpp"

namespace hilt::rins {
namespace {

constexpr std::array<unsigned, 11> kBauds = {9600,   19200,  38400,  57600,  115200, 230400,
                                             460800, 500000, 576000, 921600, 1000000};

[[noreturn]] void bad(std::string_view spec, const std::string& why) {
  throw InputError("bad link spec '" + std::string(spec) + "': " + why);
}

template <class T>
bool parse_number(std::string_view text, T& out) {
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

// Splits "a=1&b=2" into keys and values; rejects empty keys, missing '=' and repeated keys.
std::map<std::string, std::string> parse_query(std::string_view spec, std::string_view query) {
  std::map<std::string, std::string> out;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view{} : query.substr(amp + 1);
    const auto eq = item.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      bad(spec, "expected KEY=VALUE, got '" + std::string(item) + "'");
    }
    std::string key(item.substr(0, eq));
    if (out.count(key)) bad(spec, "'" + key + "' given twice");
    out.emplace(std::move(key), std::string(item.substr(eq + 1)));
  }
  return out;
}

SerialSettings parse_serial(std::string_view spec, std::string_view rest) {
  SerialSettings s;
  const auto q = rest.find('?');
  s.device = std::string(rest.substr(0, q));
  if (s.device.empty()) bad(spec, "no device (expected serial:/dev/ttyUSB0?baud=460800)");
  if (q == std::string_view::npos) return s;
  for (const auto& [key, value] : parse_query(spec, rest.substr(q + 1))) {
    if (key == "baud") {
      if (!parse_number(value, s.baud) ||
          std::find(kBauds.begin(), kBauds.end(), s.baud) == kBauds.end()) {
        std::string list;
        for (unsigned b : kBauds) list += (list.empty() ? "" : ", ") + std::to_string(b);
        bad(spec, "baud '" + value + "' is not one of " + list);
      }
    } else if (key == "parity") {
      if (value == "none")
        s.parity = Parity::kNone;
      else if (value == "odd")
        s.parity = Parity::kOdd;
      else if (value == "even")
        s.parity = Parity::kEven;
      else
        bad(spec, "parity '" + value + "' is not none, odd or even");
    } else if (key == "stop") {
      if (value == "1")
        s.stop_bits = StopBits::kOne;
      else if (value == "2")
        s.stop_bits = StopBits::kTwo;
      else
        bad(spec, "stop '" + value + "' is not 1 or 2");
    } else if (key == "flow") {
      if (value == "none")
        s.flow = FlowControl::kNone;
      else if (value == "hardware" || value == "rtscts")
        s.flow = FlowControl::kHardware;
      else if (value == "software" || value == "xonxoff")
        s.flow = FlowControl::kSoftware;
      else
        bad(spec, "flow '" + value + "' is not none, hardware or software");
    } else {
      bad(spec, "unknown serial setting '" + key + "' (baud, parity, stop, flow)");
    }
  }
  return s;
}

TcpSettings parse_tcp(std::string_view spec, std::string_view rest) {
  TcpSettings t;
  const auto q = rest.find('?');
  const std::string_view address = rest.substr(0, q);
  std::string_view host, port;
  if (address.starts_with('[')) {  // [IPv6]:PORT
    const auto close = address.find("]:");
    if (close == std::string_view::npos) bad(spec, "expected tcp:[ADDRESS]:PORT");
    host = address.substr(1, close - 1);
    port = address.substr(close + 2);
  } else {
    const auto colon = address.rfind(':');
    if (colon == std::string_view::npos) bad(spec, "expected tcp:HOST:PORT");
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
  }
  if (host.empty()) bad(spec, "no host (expected tcp:HOST:PORT)");
  unsigned port_number = 0;
  if (!parse_number(port, port_number) || port_number == 0 || port_number > 65535) {
    bad(spec, "port '" + std::string(port) + "' is not a number in 1..65535");
  }
  t.host = std::string(host);
  t.port = static_cast<std::uint16_t>(port_number);
  if (q == std::string_view::npos) return t;
  for (const auto& [key, value] : parse_query(spec, rest.substr(q + 1))) {
    double seconds = 0;
    const bool ok = parse_number(value, seconds) && std::isfinite(seconds) && seconds >= 0;
    if (key == "reconnect") {
      if (!ok) bad(spec, "reconnect '" + value + "' is not a number of seconds >= 0");
      t.reconnect_s = seconds;
    } else if (key == "connect_timeout") {
      if (!ok || seconds <= 0) bad(spec, "connect_timeout '" + value + "' is not seconds > 0");
      t.connect_timeout_s = seconds;
    } else {
      bad(spec, "unknown tcp setting '" + key + "' (reconnect, connect_timeout)");
    }
  }
  return t;
}

std::string seconds_text(double s) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, s);
  return std::string(buf, ec == std::errc() ? end : buf);
}

}  // namespace

LinkSpec parse_link_spec(std::string_view spec) {
  if (spec.starts_with("serial:")) return parse_serial(spec, spec.substr(7));
  if (spec.starts_with("tcp:")) return parse_tcp(spec, spec.substr(4));
  bad(spec, "expected serial:DEVICE[?baud=460800&parity=none&stop=1&flow=none] or tcp:HOST:PORT");
}

std::string to_string(const LinkSpec& spec) {
  if (const auto* s = std::get_if<SerialSettings>(&spec)) {
    const char* parity = s->parity == Parity::kNone  ? "none"
                         : s->parity == Parity::kOdd ? "odd"
                                                     : "even";
    const char* flow = s->flow == FlowControl::kNone       ? "none"
                       : s->flow == FlowControl::kHardware ? "hardware"
                                                           : "software";
    return "serial:" + s->device + "?baud=" + std::to_string(s->baud) + "&parity=" + parity +
           "&stop=" + (s->stop_bits == StopBits::kOne ? "1" : "2") + "&flow=" + flow;
  }
  const auto& t = std::get<TcpSettings>(spec);
  const bool v6 = t.host.find(':') != std::string::npos;
  return "tcp:" + (v6 ? "[" + t.host + "]" : t.host) + ":" + std::to_string(t.port) +
         "?reconnect=" + seconds_text(t.reconnect_s) +
         "&connect_timeout=" + seconds_text(t.connect_timeout_s);
}

std::unique_ptr<Link> open_link(const LinkSpec& spec) {
  if (const auto* s = std::get_if<SerialSettings>(&spec)) return std::make_unique<SerialLink>(*s);
  return std::make_unique<TcpLink>(std::get<TcpSettings>(spec));
}

}  // namespace hilt::rins
