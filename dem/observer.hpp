#pragma once
// Measurements stream from a run through observers: each is told when measurement starts and is
// handed the cell every `sample_every_steps()` steps after that. Observers keep their own state in
// constant memory, save it into checkpoints and write their results (DESIGN.md §1, "Measured").
#include <cstddef>
#include <cstdint>
#include <string>

namespace granmix::common {
class Hdf5File;
}

namespace granmix::dem {

class ShearCell;

// From this many grains an observer's sample is shared among the cell's threads (each its part, with
// the arithmetic of one thread or exact sums, so any thread count gives the same sums); below it a fork
// (~2.5 µs on this project's machine) costs more than the work it splits.
inline constexpr std::size_t min_grains_to_share_samples = 4096;

class Observer {
 public:
  virtual ~Observer() = default;
  virtual std::string name() const = 0;
  virtual std::int64_t sample_every_steps() const = 0;
  virtual void start(const ShearCell& cell) = 0;
  virtual void sample(const ShearCell& cell) = 0;
  virtual void save(common::Hdf5File& file, const std::string& group) const = 0;
  virtual void load(const common::Hdf5File& file, const std::string& group) = 0;
  virtual void write_results(common::Hdf5File& file) const = 0;
};

}  // namespace granmix::dem
