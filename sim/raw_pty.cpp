#include "sim/raw_pty.hpp"

#include <pty.h>
#include <termios.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"

namespace hilt::sim {

RawPty open_raw_pty(const std::string& who) {
  RawPty pty;
  char name[256] = {};
  if (::openpty(&pty.master, &pty.slave, name, nullptr, nullptr) < 0)
    throw Error(who + ": openpty: " + std::strerror(errno));
  pty.name = name;
  termios tio{};
  if (::tcgetattr(pty.slave, &tio) == 0) {
    ::cfmakeraw(&tio);
    ::cfsetispeed(&tio, B460800);
    ::cfsetospeed(&tio, B460800);
    ::tcsetattr(pty.slave, TCSANOW, &tio);
  }
  return pty;
}

void point_symlink(const std::string& link_path, const std::string& target) {
  std::error_code ec;
  const std::string tmp = link_path + ".new";
  std::filesystem::remove(tmp, ec);
  std::filesystem::create_symlink(target, tmp, ec);
  if (!ec) std::filesystem::rename(tmp, link_path, ec);
  if (ec)
    throw Error("cannot create the link " + link_path + " to " + target + ": " + ec.message());
}

}  // namespace hilt::sim
