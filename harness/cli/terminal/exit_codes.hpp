#pragma once
// The exit codes of every hilt command.
namespace hilt::terminal {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFail = 1;   // a verdict of fail (hilt run)
inline constexpr int kExitError = 2;  // bad input, error, abort

}  // namespace hilt::terminal
