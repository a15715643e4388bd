#include "rins_io/link_spec.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>

#include "rins_io/messages.hpp"
#include "rins_io/modbus_unit_link.hpp"
#include "rins_io/rins_mb1.hpp"
#include "rins_io/serial_link.hpp"
#include "rins_io/tcp_link.hpp"

namespace hilt::rins_io {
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
    } else if (key == "reconnect") {
      double seconds = 0;
      if (!parse_number(value, seconds) || !std::isfinite(seconds) || seconds < 0)
        bad(spec, "reconnect '" + value + "' is not a number of seconds >= 0");
      s.reconnect_s = seconds;
    } else {
      bad(spec, "unknown serial setting '" + key + "' (baud, parity, stop, flow, reconnect)");
    }
  }
  return s;
}

// HOST:PORT or [IPv6]:PORT; `default_port` (0: none) when the port may be left out.
void parse_address(std::string_view spec, std::string_view address, std::string_view scheme,
                   unsigned default_port, std::string& host_out, unsigned& port_out) {
  std::string_view host, port;
  const std::string form = std::string(scheme) + (default_port ? ":HOST[:PORT]" : ":HOST:PORT");
  if (address.starts_with('[')) {  // [IPv6]:PORT
    const auto close = address.find(']');
    if (close == std::string_view::npos)
      bad(spec, "expected " + std::string(scheme) + ":[ADDRESS]:PORT");
    host = address.substr(1, close - 1);
    // Brackets hold an IPv6 address only ("[8[]" is none, and its text could not be read back).
    if (host.find(':') == std::string_view::npos ||
        host.find_first_of("[]") != std::string_view::npos)
      bad(spec, "'" + std::string(host) + "' in brackets is not an IPv6 address");
    const std::string_view after = address.substr(close + 1);
    if (after.empty() && default_port == 0)
      bad(spec, "expected " + std::string(scheme) + ":[ADDRESS]:PORT");
    if (!after.empty() && !after.starts_with(':')) bad(spec, "expected " + form);
    port = after.empty() ? std::string_view{} : after.substr(1);
  } else {
    const auto colon = address.rfind(':');
    if (colon == std::string_view::npos && default_port == 0) bad(spec, "expected " + form);
    host = address.substr(0, colon);
    port = colon == std::string_view::npos ? std::string_view{} : address.substr(colon + 1);
    // "a:b:4001" or "1]x:4001" would name no host; the spec's canonical text could not be read
    // back either (found by tests/fuzz/link_spec_fuzz).
    if (host.find_first_of("[]:") != std::string_view::npos)
      bad(spec, "host '" + std::string(host) +
                    "' is not a name or an IPv4 address (an IPv6 address goes in brackets: " +
                    std::string(scheme) + ":[ADDRESS]:PORT)");
  }
  if (host.empty()) bad(spec, "no host (expected " + form + ")");
  unsigned port_number = default_port;
  if ((!port.empty() || default_port == 0) &&
      (!parse_number(port, port_number) || port_number == 0 || port_number > 65535)) {
    bad(spec, "port '" + std::string(port) + "' is not a number in 1..65535");
  }
  host_out = std::string(host);
  port_out = port_number;
}

TcpSettings parse_tcp(std::string_view spec, std::string_view rest) {
  TcpSettings t;
  const auto q = rest.find('?');
  unsigned port_number = 0;
  parse_address(spec, rest.substr(0, q), "tcp", 0, t.host, port_number);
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

// unit, timeout, imu (both transports); false for a key it does not know.
bool parse_modbus_common(std::string_view spec, const std::string& key, const std::string& value,
                         ModbusSettings& m) {
  if (key == "unit") {
    if (!parse_number(value, m.unit_id) || m.unit_id < 1 || m.unit_id > 247)
      bad(spec, "unit '" + value + "' is not a Modbus unit id in 1..247");
  } else if (key == "timeout") {
    double s = 0;
    if (!parse_number(value, s) || !std::isfinite(s) || s < 0.001 || s > 10)
      bad(spec, "timeout '" + value + "' is not seconds in 0.001..10");
    m.timeout_s = s;
  } else if (key == "imu") {
    if (value != "on" && value != "off") bad(spec, "imu '" + value + "' is not on or off");
    m.imu = value == "on";
  } else {
    return false;
  }
  return true;
}

ModbusSettings parse_modbus_tcp(std::string_view spec, std::string_view rest) {
  ModbusSettings m;
  m.endpoint.transport = modbus::Transport::kTcp;
  const auto q = rest.find('?');
  unsigned port = 0;
  parse_address(spec, rest.substr(0, q), "modbus-tcp", 502, m.endpoint.host, port);
  m.endpoint.port = static_cast<int>(port);
  if (q == std::string_view::npos) return m;
  for (const auto& [key, value] : parse_query(spec, rest.substr(q + 1))) {
    if (!parse_modbus_common(spec, key, value, m))
      bad(spec, "unknown modbus-tcp setting '" + key + "' (unit, timeout, imu)");
  }
  return m;
}

ModbusSettings parse_modbus_rtu(std::string_view spec, std::string_view rest) {
  ModbusSettings m;
  m.endpoint.transport = modbus::Transport::kRtu;
  const auto q = rest.find('?');
  m.endpoint.device = std::string(rest.substr(0, q));
  if (m.endpoint.device.empty())
    bad(spec, "no device (expected modbus-rtu:/dev/ttyUSB0?baud=460800&unit=1)");
  if (q != std::string_view::npos) {
    for (const auto& [key, value] : parse_query(spec, rest.substr(q + 1))) {
      if (parse_modbus_common(spec, key, value, m)) continue;
      if (key == "baud") {
        unsigned baud = 0;
        if (!parse_number(value, baud) ||
            std::find(kBauds.begin(), kBauds.end(), baud) == kBauds.end()) {
          std::string list;
          for (unsigned b : kBauds) list += (list.empty() ? "" : ", ") + std::to_string(b);
          bad(spec, "baud '" + value + "' is not one of " + list);
        }
        m.endpoint.baud = static_cast<int>(baud);
      } else if (key == "parity") {
        if (value == "none")
          m.endpoint.parity = 'N';
        else if (value == "odd")
          m.endpoint.parity = 'O';
        else if (value == "even")
          m.endpoint.parity = 'E';
        else
          bad(spec, "parity '" + value + "' is not none, odd or even");
      } else if (key == "stop") {
        if (value != "1" && value != "2") bad(spec, "stop '" + value + "' is not 1 or 2");
        m.endpoint.stop_bits = value == "1" ? 1 : 2;
      } else {
        bad(spec,
            "unknown modbus-rtu setting '" + key + "' (baud, parity, stop, unit, timeout, imu)");
      }
    }
  }
  // The ICD's budget with the best case (NAV records only); the link checks again with the
  // unit's own record size and rate once it is open.
  const std::string problem =
      mb1::rtu_budget_problem(static_cast<unsigned>(m.endpoint.baud),
                              modbus_bits_per_byte(m.endpoint), mb1::kNavRecord, kNavRateHz);
  if (!problem.empty()) bad(spec, problem);
  return m;
}

std::string seconds_text(double s) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, s);
  return std::string(buf, ec == std::errc() ? end : buf);
}

}  // namespace

int modbus_bits_per_byte(const modbus::Endpoint& e) noexcept {
  return 1 + e.data_bits + (e.parity == 'N' ? 0 : 1) + e.stop_bits;
}

LinkSpec parse_link_spec(std::string_view spec) {
  if (spec.starts_with("serial:")) return parse_serial(spec, spec.substr(7));
  if (spec.starts_with("tcp:")) return parse_tcp(spec, spec.substr(4));
  if (spec.starts_with("modbus-tcp:")) return parse_modbus_tcp(spec, spec.substr(11));
  if (spec.starts_with("modbus-rtu:")) return parse_modbus_rtu(spec, spec.substr(11));
  bad(spec,
      "expected serial:DEVICE[?baud=460800&parity=none&stop=1&flow=none], tcp:HOST:PORT, "
      "modbus-tcp:HOST:PORT?unit=1 or modbus-rtu:DEVICE?baud=460800&unit=1");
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
           "&stop=" + (s->stop_bits == StopBits::kOne ? "1" : "2") + "&flow=" + flow +
           // Only when not the default: the canonical spec of every existing station stays.
           (s->reconnect_s != SerialSettings{}.reconnect_s
                ? "&reconnect=" + seconds_text(s->reconnect_s)
                : std::string());
  }
  if (const auto* m = std::get_if<ModbusSettings>(&spec)) {
    const modbus::Endpoint& e = m->endpoint;
    std::string text;
    if (e.transport == modbus::Transport::kTcp) {
      const bool v6 = e.host.find(':') != std::string::npos;
      text =
          "modbus-tcp:" + (v6 ? "[" + e.host + "]" : e.host) + ":" + std::to_string(e.port) + "?";
    } else {
      const char* parity = e.parity == 'N' ? "none" : e.parity == 'O' ? "odd" : "even";
      text = "modbus-rtu:" + e.device + "?baud=" + std::to_string(e.baud) + "&parity=" + parity +
             "&stop=" + std::to_string(e.stop_bits) + "&";
    }
    text += "unit=" + std::to_string(m->unit_id) + "&timeout=" + seconds_text(m->timeout_s);
    if (m->imu) text += std::string("&imu=") + (*m->imu ? "on" : "off");
    return text;
  }
  const auto& t = std::get<TcpSettings>(spec);
  const bool v6 = t.host.find(':') != std::string::npos;
  return "tcp:" + (v6 ? "[" + t.host + "]" : t.host) + ":" + std::to_string(t.port) +
         "?reconnect=" + seconds_text(t.reconnect_s) +
         "&connect_timeout=" + seconds_text(t.connect_timeout_s);
}

std::unique_ptr<Link> open_link(const LinkSpec& spec) {
  if (const auto* s = std::get_if<SerialSettings>(&spec)) return std::make_unique<SerialLink>(*s);
  if (const auto* m = std::get_if<ModbusSettings>(&spec))
    return std::make_unique<ModbusUnitLink>(*m);
  return std::make_unique<TcpLink>(std::get<TcpSettings>(spec));
}

}  // namespace hilt::rins_io
