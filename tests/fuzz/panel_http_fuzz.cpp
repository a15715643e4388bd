// libFuzzer target: HTTP requests to the operator panel's real server (panel_fuzz_server.hpp),
// over loopback: the Beast parser, the size limits, the access checks (Host, Origin, cookies,
// CSRF) and the Api's handlers behind them. Every input must be answered with a well-formed
// HTTP status line, or the connection closed, within 10 s; the server must stay up.
#include <cstdint>
#include <string>

#include "tests/fuzz/panel_fuzz_server.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  hilt::fuzz::PanelUnderFuzz& panel = hilt::fuzz::PanelUnderFuzz::get();
  const std::string request = panel.fill(std::string(reinterpret_cast<const char*>(data), size));
  const std::string response = hilt::fuzz::exchange(panel.port(), request);
  if (!response.empty() && response.rfind("HTTP/1.", 0) != 0)
    hilt::fuzz::fail("the panel answered something that is not HTTP");
  hilt::fuzz::check_still_serving(panel);
  return 0;
}
