#pragma once
// TCP client link to a serial device server in raw mode (the same byte stream as the serial line).
// When the peer is lost it reconnects for up to TcpSettings::reconnect_s, one attempt per
// read_some() call, so read_some() still returns within its timeout; after that it throws
// LinkError. report() lists "link_lost" and "link_restored" events at their byte offsets.
// Not thread-safe: one thread reads and writes.
#include <memory>

#include "rins_io/link.hpp"
#include "rins_io/link_spec.hpp"

namespace hilt::rins_io {

class TcpLink final : public Link {
 public:
  // Connects; throws LinkError "cannot connect to tcp:HOST:PORT: Connection refused".
  explicit TcpLink(const TcpSettings& settings);
  ~TcpLink() override;
  TcpLink(const TcpLink&) = delete;
  TcpLink& operator=(const TcpLink&) = delete;

  ReadResult read_some(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  void write(std::span<const std::uint8_t> bytes) override;
  void close() noexcept override;
  std::string description() const override;
  LinkCounters counters() const override;
  std::vector<LinkEvent> take_events() override;

  // Successful reconnections since the link was opened.
  int reconnects() const noexcept;
  bool connected() const noexcept;

  static constexpr std::chrono::milliseconds kWriteTimeout{2000};

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hilt::rins_io
