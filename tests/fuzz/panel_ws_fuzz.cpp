// libFuzzer target: WebSocket traffic to the operator panel's real server (panel_fuzz_server.hpp)
// after a real handshake (this panel's Origin and a client's cookie). Byte 0 chooses: even, the
// rest goes on the wire as it is (frames as the fuzzer makes them: masks, lengths, opcodes,
// fragments, control frames); odd, the rest is split at 0xFF bytes into messages that are sent as
// well-formed masked frames (text, binary, ping, close by their first byte). The server must
// close or keep pushing, never crash or hang, and answer HTTP afterwards.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/panel_fuzz_server.hpp"

namespace {

// A client frame: FIN, `opcode`, masked with a fixed key (the server unmasks any key).
std::string frame(std::uint8_t opcode, const std::string& payload) {
  std::string f;
  f += static_cast<char>(0x80 | opcode);
  const std::size_t n = payload.size();
  if (n < 126) {
    f += static_cast<char>(0x80 | n);
  } else if (n < 65536) {
    f += static_cast<char>(0x80 | 126);
    f += static_cast<char>(n >> 8);
    f += static_cast<char>(n & 0xFF);
  } else {
    f += static_cast<char>(0x80 | 127);
    for (int shift = 56; shift >= 0; shift -= 8) f += static_cast<char>((n >> shift) & 0xFF);
  }
  const char key[4] = {0x12, 0x34, 0x56, 0x78};
  f.append(key, 4);
  for (std::size_t i = 0; i < n; ++i) f += static_cast<char>(payload[i] ^ key[i % 4]);
  return f;
}

std::string as_messages(const std::string& rest) {
  static constexpr std::uint8_t kOpcodes[4] = {0x1, 0x2, 0x9, 0x8};
  std::string wire;
  std::size_t start = 0;
  while (start <= rest.size()) {
    std::size_t end = rest.find('\xFF', start);
    if (end == std::string::npos) end = rest.size();
    const std::string message = rest.substr(start, end - start);
    const std::uint8_t op =
        message.empty() ? 0x1 : kOpcodes[static_cast<std::uint8_t>(message[0]) % 4];
    wire += frame(op, message);
    start = end + 1;
  }
  return wire;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  hilt::fuzz::PanelUnderFuzz& panel = hilt::fuzz::PanelUnderFuzz::get();
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  const int fd = hilt::fuzz::connect_to(panel.port());
  hilt::fuzz::send_all(fd, "GET /ws HTTP/1.1\r\nHost: " + panel.host() +
                               "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                               "Sec-WebSocket-Version: 13\r\n"
                               "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: http://" +
                               panel.host() + "\r\nCookie: " + panel.cookie() + "\r\n\r\n");
  // The handshake's answer first, so that the fuzz bytes reach the WebSocket, not the HTTP parser.
  std::string head;
  while (head.find("\r\n\r\n") == std::string::npos) {
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, 10000);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0)
      hilt::fuzz::fail("the panel did not answer the WebSocket handshake within 10 s");
    char c;
    const ssize_t n = ::recv(fd, &c, 1, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    head += c;
  }
  if (head.rfind("HTTP/1.1 101", 0) != 0) {
    std::fprintf(stderr, "the WebSocket handshake was refused: '%s'\n", head.c_str());
    std::abort();
  }
  hilt::fuzz::send_all(fd, data[0] % 2 == 0 ? rest : as_messages(rest));
  ::shutdown(fd, SHUT_WR);
  hilt::fuzz::read_to_end(fd);
  ::close(fd);
  hilt::fuzz::check_still_serving(panel);
  return 0;
}
