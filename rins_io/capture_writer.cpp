#include "rins_io/capture_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <utility>

#include "core/utc_time.hpp"
#include "rins_io/link_spec.hpp"
#include "rins_io/stats_json.hpp"

namespace hilt::rins_io {
namespace {

constexpr std::size_t kBufferBytes = 1 << 18;
constexpr std::size_t kMaxPending = 4;

std::string errno_text() { return std::strerror(errno); }

void write_all(int fd, const std::uint8_t* data, std::size_t size, const std::string& name) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error("cannot write " + name + ": " + errno_text());
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void fsync_directory_of(const std::filesystem::path& file) noexcept {
  const auto dir = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

nlohmann::ordered_json link_json(const std::string& link) {
  nlohmann::ordered_json j;
  try {
    const LinkSpec spec = parse_link_spec(link);
    if (const auto* s = std::get_if<SerialSettings>(&spec)) {
      j["type"] = "serial";
      j["device"] = s->device;
      j["baud"] = s->baud;
      j["data_bits"] = 8;
      j["parity"] = s->parity == Parity::kNone  ? "none"
                    : s->parity == Parity::kOdd ? "odd"
                                                : "even";
      j["stop_bits"] = s->stop_bits == StopBits::kOne ? 1 : 2;
      j["flow"] = s->flow == FlowControl::kNone       ? "none"
                  : s->flow == FlowControl::kHardware ? "hardware"
                                                      : "software";
    } else if (const auto* m = std::get_if<ModbusSettings>(&spec)) {
      const bool tcp = m->endpoint.transport == modbus::Transport::kTcp;
      j["type"] = tcp ? "modbus-tcp" : "modbus-rtu";
      j["icd"] = "RINS-MB-1";
      if (tcp) {
        j["host"] = m->endpoint.host;
        j["port"] = m->endpoint.port;
      } else {
        j["device"] = m->endpoint.device;
        j["baud"] = m->endpoint.baud;
        j["parity"] = std::string(1, m->endpoint.parity);
      }
      j["unit_id"] = m->unit_id;
    } else {
      const auto& t = std::get<TcpSettings>(spec);
      j["type"] = "tcp";
      j["host"] = t.host;
      j["port"] = t.port;
      j["reconnect_s"] = t.reconnect_s;
    }
  } catch (const InputError&) {
    j["type"] = "other";  // e.g. an in-process link of the simulated rig
  }
  j["spec"] = link;
  return j;
}

}  // namespace

std::filesystem::path CaptureWriter::sidecar_path_for(const std::filesystem::path& capture) {
  return std::filesystem::path(capture).replace_extension(".json");
}

CaptureWriter::CaptureWriter(std::filesystem::path path, std::string link,
                             CaptureWriterOptions options)
    : path_(std::move(path)),
      sidecar_path_(sidecar_path_for(path_)),
      link_(std::move(link)),
      options_(std::move(options)) {
  if (path_.extension() == ".json") {
    throw InputError("capture file " + path_.string() +
                     " must not end in .json (its sidecar is FILE.json)");
  }
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (options_.overwrite ? O_TRUNC : O_EXCL);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) {
    if (errno == EEXIST) {
      throw InputError("capture file " + path_.string() +
                       " already exists (choose another name or remove it)");
    }
    throw Error("cannot create " + path_.string() + ": " + errno_text());
  }
  fsync_directory_of(path_);
  buffer_.reserve(kBufferBytes);
  thread_ = std::thread([this] { write_blocks(); });
  start_wall_ = std::chrono::system_clock::now();
  start_utc_ = utc_text(start_wall_);
  last_sync_ = std::chrono::steady_clock::now();
  write_sidecar(false, "");
}

CaptureWriter::~CaptureWriter() {
  if (!closed_) {
    try {
      close("aborted");
    } catch (...) {  // never throw from a destructor; the bytes written so far stay on disk
    }
  }
  stop_thread();
  if (fd_ >= 0) ::close(fd_);
}

void CaptureWriter::on_bytes(std::span<const std::uint8_t> bytes) {
  write(bytes);
  tick();
}

void CaptureWriter::write(std::span<const std::uint8_t> bytes) {
  if (closed_) throw Error("capture " + path_.string() + " is closed");
  bytes_ += bytes.size();
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  if (buffer_.size() >= kBufferBytes) flush_buffer();
}

void CaptureWriter::flush_buffer() {
  if (buffer_.empty()) return;
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return pending_.size() < kMaxPending || error_; });
  if (error_) std::rethrow_exception(error_);
  Block next;
  if (!spare_.empty()) {
    next = std::move(spare_.back());
    spare_.pop_back();
  }
  next.clear();
  next.reserve(kBufferBytes);
  pending_.push_back(std::exchange(buffer_, std::move(next)));
  changed_.notify_all();
}

void CaptureWriter::drain() {
  flush_buffer();
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [this] { return (pending_.empty() && !writing_) || error_; });
  if (error_) std::rethrow_exception(error_);
}

void CaptureWriter::write_blocks() {
  std::unique_lock lock(mutex_);
  while (true) {
    changed_.wait(lock, [this] { return quit_ || !pending_.empty(); });
    if (pending_.empty()) return;  // quit_ with nothing left to write
    Block block = std::move(pending_.front());
    pending_.pop_front();
    writing_ = true;
    lock.unlock();
    std::exception_ptr error;
    try {
      sha_.update(block);
      write_all(fd_, block.data(), block.size(), path_.string());
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    writing_ = false;
    spare_.push_back(std::move(block));
    if (error && !error_) error_ = error;
    changed_.notify_all();
  }
}

void CaptureWriter::stop_thread() noexcept {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    changed_.notify_all();
  }
  thread_.join();
}

void CaptureWriter::tick() {
  if (std::chrono::steady_clock::now() - last_sync_ >= options_.sync_interval) sync();
}

void CaptureWriter::sync() {
  if (closed_) return;
  drain();
  if (::fdatasync(fd_) != 0) throw Error("cannot sync " + path_.string() + ": " + errno_text());
  last_sync_ = std::chrono::steady_clock::now();
  write_sidecar(false, "");
}

FileDigest CaptureWriter::close(const std::string& end_reason) {
  if (closed_) return digest_;
  drain();
  stop_thread();
  if (::fsync(fd_) != 0) throw Error("cannot sync " + path_.string() + ": " + errno_text());
  write_sidecar(true, end_reason);
  closed_ = true;
  digest_ = {bytes_, Sha256(sha_).hex_digest()};
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error("cannot close " + path_.string() + ": " + errno_text());
  return digest_;
}

void CaptureWriter::write_sidecar(bool complete, const std::string& end_reason) {
  const auto now = std::chrono::system_clock::now();
  nlohmann::ordered_json j;
  j["format"] = "hilt-capture-1";
  j["icd"] = "RINS-SER-1";
  j["file"] = path_.filename().string();
  j["link"] = link_json(link_);
  j["start_utc"] = start_utc_;
  j["end_utc"] = utc_text(now);
  j["duration_s"] = std::chrono::duration<double>(now - start_wall_).count();
  j["bytes"] = bytes_;
  Sha256 so_far = sha_;  // hash of the bytes so far; the running hash continues
  j["sha256"] = so_far.hex_digest();
  j["complete"] = complete;
  if (complete) j["end_reason"] = end_reason;
  nlohmann::ordered_json stats;
  stats["frames"] = frames_json(stats_);
  stats["bytes_parsed"] = stats_.bytes;
  j["stats"] = stats;
  if (!link_report_.counters.empty() || !link_report_.events.empty()) {
    nlohmann::ordered_json counters = nlohmann::ordered_json::object();
    for (const auto& [name, value] : link_report_.counters) counters[name] = value;
    j["link_stats"] = counters;
    nlohmann::ordered_json events = nlohmann::ordered_json::array();
    for (const LinkEvent& e : link_report_.events)
      events.push_back({{"byte_offset", e.byte_offset},
                        {"kind", std::string(to_string(e.kind))},
                        {"detail", e.detail}});
    j["link_events"] = events;
  }
  for (const auto& [key, value] : options_.extra) j[key] = value;

  const std::string text = j.dump(2) + "\n";
  const auto tmp = std::filesystem::path(sidecar_path_).concat(".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot create " + tmp.string() + ": " + errno_text());
  try {
    write_all(fd, reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), tmp.string());
  } catch (...) {
    ::close(fd);
    throw;
  }
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  if (!synced) throw Error("cannot sync " + tmp.string() + ": " + errno_text());
  if (std::rename(tmp.c_str(), sidecar_path_.c_str()) != 0) {
    throw Error("cannot write " + sidecar_path_.string() + ": " + errno_text());
  }
}

}  // namespace hilt::rins_io
