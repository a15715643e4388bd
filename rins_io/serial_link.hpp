#pragma once
// Serial port link (RS-422 adapter, USB serial, or a pseudo-terminal) through Boost.Asio.
// Opened exclusively (TIOCEXCL and flock), so a second program gets "device busy" instead of
// stealing bytes. When the device is lost (EIO, end of file: an adapter unplugged) it re-opens the
// same path for up to SerialSettings::reconnect_s, one attempt per read_some() call (which still
// returns within its timeout), then throws LinkError; report() lists "link_lost" and
// "link_restored" events at their byte offsets. Not thread-safe: one thread reads and writes.
#include <memory>

#include "rins_io/link.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::rins_io {

class SerialLink final : public Link {
 public:
  // Throws LinkError: "cannot open /dev/ttyUSB9: No such file or directory", "... busy ...".
  explicit SerialLink(const SerialSettings& settings);
  ~SerialLink() override;
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  ReadResult read_some(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  void write(std::span<const std::uint8_t> bytes) override;
  void close() noexcept override;
  std::string description() const override;
  LinkCounters counters() const override;
  std::vector<LinkEvent> take_events() override;

  // How long write() waits for the port (hardware flow control may hold it) before LinkError.
  static constexpr std::chrono::milliseconds kWriteTimeout{2000};

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::rins_io
