#pragma once
// ACL has no host watchdog: a harness that dies leaves the table doing what it was last told. The
// keeper is a second process (hilt re-executed as `hilt keeper`, in its own session so that a
// terminal's Ctrl-C or hang-up does not take it along) that holds a Unix socket to the harness and
// a copy of the harness's link to the controller. When the socket reaches end-of-file without the
// harness having stood it down (kill -9, a crash), it puts every axis Off, opens the interlocks,
// releases the lockout and records what it did (docs/turntable.md "The keeper").
#include <sys/types.h>

#include <string>

#include "turntable/acl_config.hpp"

namespace hilt::turntable {

class AclKeeper {
 public:
  // Starts the keeper with `link_fd` (the open link) and waits until it reports ready; throws
  // Error when it cannot be started.
  AclKeeper(const AclOptions& options, int link_fd);
  ~AclKeeper();  // stand_down()
  AclKeeper(const AclKeeper&) = delete;
  AclKeeper& operator=(const AclKeeper&) = delete;

  // Hands the keeper the link again after it was reopened.
  void hand_link(int link_fd) noexcept;
  // The harness has safed the table itself: the keeper exits without sending anything.
  void stand_down() noexcept;
  pid_t pid() const noexcept { return pid_; }

 private:
  int channel_ = -1;
  pid_t pid_ = -1;
};

// The keeper's side (`hilt keeper`): `channel_fd` is its end of the socket; the options come from
// the command line the harness built (keeper_arguments). Returns the exit code.
int run_acl_keeper(const AclOptions& options, int channel_fd);

// The options as one argument string, and back (the harness's and the keeper's sides).
std::string keeper_arguments(const AclOptions& options);
AclOptions parse_keeper_arguments(const std::string& text);

}  // namespace hilt::turntable
