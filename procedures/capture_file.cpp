#include "procedures/capture_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace hilt::procedures {

namespace {
constexpr auto kSyncInterval = std::chrono::milliseconds(500);

std::string errno_text() { return std::strerror(errno); }
}  // namespace

CaptureFile::CaptureFile(std::filesystem::path path) : path_(std::move(path)) {
  std::error_code ec;
  if (path_.has_parent_path()) std::filesystem::create_directories(path_.parent_path(), ec);
  if (ec)
    throw hilt::Error("cannot create directory " + path_.parent_path().string() + ": " +
                      ec.message());
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0)
    throw hilt::Error("cannot create capture file " + path_.string() + ": " + errno_text());
  file_.reset(::fdopen(fd, "wb"));
  if (!file_) {
    ::close(fd);
    throw hilt::Error("cannot open capture file " + path_.string() + ": " + errno_text());
  }
  last_sync_ = std::chrono::steady_clock::now();
}

CaptureFile::~CaptureFile() {
  if (!file_) return;
  std::fflush(file_.get());
  ::fsync(::fileno(file_.get()));
}

void CaptureFile::write(std::span<const std::uint8_t> bytes) {
  if (!file_) throw hilt::Error("capture file " + path_.string() + " is closed");
  if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_.get()) != bytes.size())
    throw hilt::Error("cannot write capture file " + path_.string() + ": " + errno_text());
  bytes_ += bytes.size();
  const auto now = std::chrono::steady_clock::now();
  if (now - last_sync_ >= kSyncInterval) {
    sync();
    last_sync_ = now;
  }
}

void CaptureFile::sync() {
  if (std::fflush(file_.get()) != 0 || ::fsync(::fileno(file_.get())) != 0)
    throw hilt::Error("cannot flush capture file " + path_.string() + ": " + errno_text());
}

void CaptureFile::close() {
  if (!file_) return;
  sync();
  std::FILE* f = file_.release();
  if (std::fclose(f) != 0)
    throw hilt::Error("cannot close capture file " + path_.string() + ": " + errno_text());
}

}  // namespace hilt::procedures
