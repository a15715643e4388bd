#include "harness/station/station_lock.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/sha256.hpp"
#include "core/utc_time.hpp"

namespace hilt::station {
namespace {

namespace fs = std::filesystem;

// One name per host: "localhost" and numeric addresses in their canonical spelling. Other names
// are compared as written (lower case): resolving them would ask a name server.
std::string normalised_host(std::string host) {
  std::transform(host.begin(), host.end(), host.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (host == "localhost") return "127.0.0.1";
  unsigned char addr[16];
  char text[INET6_ADDRSTRLEN];
  if (::inet_pton(AF_INET, host.c_str(), addr) == 1 &&
      ::inet_ntop(AF_INET, addr, text, sizeof text))
    return text;
  if (::inet_pton(AF_INET6, host.c_str(), addr) == 1 &&
      ::inet_ntop(AF_INET6, addr, text, sizeof text))
    return std::string("[") + text + "]";
  return host;
}

std::string tcp_key(const std::string& host, int port) {
  return fmt::format("tcp:{}:{}", normalised_host(host), port);
}

// The device behind every symlink (/dev/serial/by-id/... names a ttyUSBn).
std::string serial_key(const std::string& device) {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(device, ec);
  return "serial:" + (ec ? device : real.string());
}

std::string endpoint_key(const modbus::Endpoint& e) {
  return e.transport == modbus::Transport::kTcp ? tcp_key(e.host, e.port) : serial_key(e.device);
}

bool writable_dir(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && ::access(dir.c_str(), W_OK | X_OK) == 0;
}

void ensure_directory(const fs::path& dir) {
  std::error_code ec;
  if (fs::create_directories(dir, ec)) ::chmod(dir.c_str(), 01777);
  if (!fs::is_directory(dir))
    throw Error("cannot create the lock directory " + dir.string() +
                (ec ? ": " + ec.message() : std::string()));
}

// A key's file: its readable part and a hash, so two keys never share a file.
fs::path lock_file(const std::string& key) {
  std::string name;
  for (char c : key) name += std::isalnum(static_cast<unsigned char>(c)) || c == '.' ? c : '_';
  if (name.size() > 80) name.resize(80);
  return lock_directory() / (name + "-" + sha256_hex(key).substr(0, 10) + ".lock");
}

std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string line;
  std::size_t start = 0;
  for (bool first = true; start < raw.size(); first = false) {
    std::size_t end = raw.find('\0', start);
    if (end == std::string::npos) end = raw.size();
    std::string arg = raw.substr(start, end - start);
    if (first) arg = fs::path(arg).filename().string();  // "hilt", not its build path
    if (!line.empty()) line += ' ';
    line += arg;
    start = end + 1;
  }
  if (line.size() > 400) line = line.substr(0, 400) + "...";
  return line;
}

std::string user_name() {
  if (const passwd* pw = ::getpwuid(::geteuid())) return pw->pw_name;
  return std::to_string(::geteuid());  // the uid is who holds it, whatever $USER says
}

std::string serialise(const LockHolder& h) {
  return fmt::format("key={}\nrole={}\ncommand={}\npid={}\nuser={}\nsince={}\nrun={}\n", h.key,
                     h.role, h.command, h.pid, h.user, h.since, h.run);
}

std::string read_all(int fd) {
  std::string text;
  char buf[1024];
  off_t at = 0;
  while (true) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, at);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
  return text;
}

LockHolder parse_holder(const std::string& text) {
  LockHolder h;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "key") h.key = value;
    if (key == "role") h.role = value;
    if (key == "command") h.command = value;
    if (key == "pid") h.pid = std::strtol(value.c_str(), nullptr, 10);
    if (key == "user") h.user = value;
    if (key == "since") h.since = value;
    if (key == "run") h.run = value;
  }
  return h;
}

void write_holder(int fd, const LockHolder& h) {
  // One write then a truncation: a reader sees the old or the new text, never an empty file.
  const std::string text = serialise(h);
  if (::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size()))
      [[maybe_unused]]
    const int rc = ::ftruncate(fd, static_cast<off_t>(text.size()));
}

struct flock whole_file(short type) {
  struct flock fl {};
  fl.l_type = type;
  fl.l_whence = SEEK_SET;
  return fl;
}

// True when some open file description holds a lock on `fd`'s file (F_OFD_GETLK tests without
// taking, so `hilt lock --status` never makes a taker fail).
bool is_held(int fd) {
  struct flock fl = whole_file(F_WRLCK);
  return ::fcntl(fd, F_OFD_GETLK, &fl) == 0 && fl.l_type != F_UNLCK;
}

}  // namespace

namespace {
fs::path& chosen_lock_directory() {
  static fs::path dir;
  return dir;
}
}  // namespace

void set_lock_directory(const fs::path& dir) { chosen_lock_directory() = dir; }

fs::path lock_directory() {
  if (!chosen_lock_directory().empty()) return chosen_lock_directory();
  if (writable_dir("/run/lock")) return "/run/lock/hilt";
  return "/tmp/hilt-locks";
}

std::vector<LockedResource> turntable_resources(const Station& station) {
  if (station.turntable.kind == TurntableKind::kSimulated) return {};
  if (is_acl(station.turntable.kind)) {
    const turntable::AclOptions& acl = station.turntable.acl;
    return {{acl.transport == turntable::AclTransport::kTcp ? tcp_key(acl.host, acl.port)
                                                            : serial_key(acl.device),
             "turntable"}};
  }
  return {{endpoint_key(station.turntable.modbus.endpoint), "turntable"}};
}

LockedResource link_resource(const rins_io::LinkSpec& spec, const std::string& what) {
  if (const auto* serial = std::get_if<rins_io::SerialSettings>(&spec))
    return {serial_key(serial->device), what};
  if (const auto* tcp = std::get_if<rins_io::TcpSettings>(&spec))
    return {tcp_key(tcp->host, tcp->port), what};
  return {endpoint_key(std::get<rins_io::ModbusSettings>(spec).endpoint), what};
}

std::vector<LockedResource> station_resources(const Station& station) {
  // The rig of a station with any simulated part is the in-process one (harness/run).
  if (station.turntable.kind == TurntableKind::kSimulated || station.unit_link == "sim") return {};
  std::vector<LockedResource> out = turntable_resources(station);
  for (const Socket& socket : station.sockets)
    out.push_back(link_resource(
        rins_io::parse_link_spec(socket.link),
        station.sockets.size() == 1 ? "unit link" : "unit link of socket " + socket.name));
  return out;
}

StationLock StationLock::take(const std::vector<LockedResource>& resources) {
  StationLock lock;
  if (resources.empty()) return lock;
  ensure_directory(lock_directory());
  LockHolder me;
  me.command = command_line();
  me.pid = ::getpid();
  me.user = user_name();
  me.since = hilt::utc_now(false);
  std::vector<LockedResource> sorted = resources;  // one order for every taker
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.key < b.key; });
  for (const LockedResource& r : sorted) {
    if (std::any_of(lock.held_.begin(), lock.held_.end(),
                    [&](const Held& h) { return h.holder.key == r.key; }))
      continue;  // one endpoint in two roles (a table and a unit on one RTU line)
    const fs::path path = lock_file(r.key);
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0)
      throw Error("cannot open the lock file " + path.string() + ": " + std::strerror(errno));
    ::fchmod(fd, 0666);  // another user's taker must open it too (umask took bits away)
    struct flock fl = whole_file(F_WRLCK);
    if (::fcntl(fd, F_OFD_SETLK, &fl) != 0) {
      const int err = errno;
      LockHolder other = parse_holder(read_all(fd));
      ::close(fd);
      if (err != EAGAIN && err != EACCES)
        throw Error("cannot lock " + path.string() + ": " + std::strerror(err));
      if (other.key.empty()) other.key = r.key;
      throw StationBusy(fmt::format("the station is in use: its {} {} is {}", r.role, r.key,
                                    describe_holder(other)) +
                        "; wait for it to end or stop it (`hilt lock --status` lists holders)");
    }
    Held held{me, fd};
    held.holder.key = r.key;
    held.holder.role = r.role;
    write_holder(fd, held.holder);
    lock.held_.push_back(std::move(held));
  }
  return lock;
}

StationLock::StationLock(StationLock&& other) noexcept : held_(std::move(other.held_)) {
  other.held_.clear();
}

StationLock& StationLock::operator=(StationLock&& other) noexcept {
  if (this != &other) {
    release();
    held_ = std::move(other.held_);
    other.held_.clear();
  }
  return *this;
}

StationLock::~StationLock() { release(); }

void StationLock::release() noexcept {
  // The file stays: removing it would race with a taker that has just opened it.
  for (Held& h : held_) ::close(h.fd);
  held_.clear();
}

void StationLock::set_run(std::int64_t run) {
  for (Held& h : held_) {
    h.holder.run = std::to_string(run);
    write_holder(h.fd, h.holder);
  }
}

std::vector<LockHolder> lock_holders() {
  std::vector<LockHolder> out;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(lock_directory(), ec)) {
    if (entry.path().extension() != ".lock") continue;
    const int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) continue;
    if (is_held(fd)) out.push_back(parse_holder(read_all(fd)));
    ::close(fd);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.key < b.key; });
  return out;
}

std::string describe_holder(const LockHolder& h) {
  if (h.pid == 0) return "held by a process that is still starting";
  return fmt::format("held by `{}` (pid {}, user {}, since {}{})", h.command, h.pid, h.user,
                     h.since, h.run.empty() ? "" : ", run " + h.run);
}

}  // namespace hilt::station
