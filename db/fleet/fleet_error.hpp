#pragma once
// Errors of the fleet server: unreachable, refused credentials, a central schema this hilt does
// not know, a connection lost in the middle of an upload. The message names the server (never with
// a password) and says what stays pending.
#include <string>

#include "core/error.hpp"

namespace hilt::fleet {

class FleetError : public hilt::Error {
 public:
  // sqlstate: the server's SQLSTATE ("" when the error is not the server's answer).
  // connection: the link to the server failed (cannot connect, lost), as opposed to the server
  // refusing one statement.
  FleetError(const std::string& message, std::string sqlstate, bool connection)
      : hilt::Error(message), sqlstate_(std::move(sqlstate)), connection_(connection) {}
  const std::string& sqlstate() const noexcept { return sqlstate_; }
  bool connection_problem() const noexcept { return connection_; }

 private:
  std::string sqlstate_;
  bool connection_;
};

}  // namespace hilt::fleet
