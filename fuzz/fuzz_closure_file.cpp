// libFuzzer target: closure/closure_file.cpp load_closure on arbitrary bytes, for each law choice.
// The contract under test: a closure file is either loaded into a law that evaluates at a valid flow
// state without throwing, or refused with std::invalid_argument (the CLI's exit code 2). Anything else
// (another exception, a crash, a sanitizer report) is a bug.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "closure/closure_file.hpp"

namespace {
const std::filesystem::path& scratch_file() {
  static const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                            ("granmix_fuzz_closure_" + std::to_string(::getpid()) + ".json");
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using granmix::closure::ClosureLawChoice;
  const auto& path = scratch_file();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size) std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  for (auto choice : {ClosureLawChoice::best, ClosureLawChoice::calibrated_paper_exponents,
                      ClosureLawChoice::calibrated_free_exponents, ClosureLawChoice::fitted_bagnold}) {
    try {
      const auto law = granmix::closure::load_closure(path, choice);
      granmix::closure::LocalFlowState state;
      state.shear_rate = 0.1;
      state.validate();
      (void)law->diffusivity(state);
    } catch (const std::invalid_argument&) {
    }
  }
  return 0;
}
