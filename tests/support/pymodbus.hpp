#pragma once
// The Python interpreter that has pymodbus (Debian's python3-pymodbus), for the tests that check
// hilt against Modbus software it did not write; "" when none has it (those tests skip).
#include <string>

#include "tests/support/child_process.hpp"

namespace hilt::testing {

// /usr/bin/python3 first: the Debian package is installed for the system interpreter, not for a
// pyenv python3 that may come first on PATH.
inline std::string python_with_pymodbus() {
  for (const char* python : {"/usr/bin/python3", "python3"}) {
    if (program_on_path(python) && run_program({python, "-c", "import pymodbus"}).exit_code == 0)
      return python;
  }
  return "";
}

}  // namespace hilt::testing
