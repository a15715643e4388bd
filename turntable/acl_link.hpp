#pragma once
// One ACL request, one reply, over TCP or a serial line: sends a message with the station's
// terminator and reads its whole reply (its length from the prefix, or up to the line's end)
// before anything else is sent. A reply that does not come within the timeout closes the link
// (a serial line is drained until quiet when reopened), so a late reply can never be taken for
// the next request's.
#include <string>

#include "core/error.hpp"
#include "turntable/acl_config.hpp"

namespace hilt::turntable {

// The controller answered with an error (a non-zero code, or a command not answered "OK").
class AclError : public Error {
 public:
  AclError(int code, std::string reply, const std::string& what)
      : Error(what), code_(code), reply_(std::move(reply)) {}
  int code() const noexcept { return code_; }
  const std::string& reply() const noexcept { return reply_; }

 private:
  int code_;
  std::string reply_;
};

class AclLink {
 public:
  explicit AclLink(AclOptions options);
  ~AclLink();
  AclLink(const AclLink&) = delete;
  AclLink& operator=(const AclLink&) = delete;

  void open();  // throws Error naming the endpoint
  void close() noexcept;
  // Takes over an open descriptor (the keeper, handed the harness's link).
  void adopt(int fd) noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }
  // Number of times the link has been (re)opened.
  int opens() const noexcept { return opens_; }

  // The reply text of one message (opens the link first when closed). A timeout closes the link
  // and is retried `retries` times on a reopened link; then Error names the message. An error
  // reply throws AclError with the controller's text.
  std::string request(const std::string& message);
  // A command: the reply must be "OK".
  void command(const std::string& message);

  const AclOptions& options() const noexcept { return options_; }

 private:
  std::string attempt(const std::string& message);
  void write_all(const std::string& bytes);
  void read_exact(char* out, std::size_t n, double deadline_s);
  char read_byte(double deadline_s);
  void drain_until_quiet() noexcept;

  AclOptions options_;
  std::string description_;
  int fd_ = -1;
  int opens_ = 0;
};

}  // namespace hilt::turntable
