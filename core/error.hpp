#pragma once
// The one project error type. Every library throws hilt::Error (or a type derived from it) with a
// message that names what failed and where (device, register, file:line), so a test engineer can
// act on it without a debugger.
#include <stdexcept>
#include <string>

namespace hilt {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad user input (files, options, values): the CLI maps it to exit code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

}  // namespace hilt
