#pragma once
// The exit codes of every granmix command, in one place: the CLI returns them, and whatever runs granmix
// as a child (the calibration sweep, predict, the test scripts) reads them with this meaning.
namespace granmix::common {

inline constexpr int exit_success = 0;
inline constexpr int exit_failure = 1;    // anything else (I/O, a failed child, a missing case)
inline constexpr int exit_bad_input = 2;  // one line naming parameter, value, valid range; nothing written
inline constexpr int exit_breakdown = 3;  // physical breakdown of a simulation
inline constexpr int exit_not_started = 127;  // a child whose executable could not be started (execve failed)

}  // namespace granmix::common
