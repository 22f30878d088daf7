#pragma once
// Third error tier (DESIGN.md §4): the simulation itself broke down physically — a NaN, an overlap
// above the allowed bound, a grain lost. Detected after the kernel, reported with the grain's id,
// position and the strain reached. The CLI maps it to exit code 3 and keeps the last good checkpoint.
#include <stdexcept>
#include <string>

namespace granmix::dem {

class PhysicalBreakdown : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granmix::dem
