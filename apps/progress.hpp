#pragma once
// A one-line progress bar with ETA on stderr, drawn only when enabled (a terminal, not --quiet).
#include <chrono>
#include <cstdio>
#include <string>

namespace granmix::apps {

class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled), start_(std::chrono::steady_clock::now()) {}

  // fraction in [0, 1] of the whole job; label says where it is.
  void update(double fraction, const std::string& label) {
    if (!enabled_) return;
    if (fraction < 0) fraction = 0;
    if (fraction > 1) fraction = 1;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (first_fraction_ < 0) first_fraction_ = fraction;
    const double done_here = fraction - first_fraction_;
    const double eta = done_here > 1e-6 ? elapsed * (1.0 - fraction) / done_here : 0.0;
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r[%s] %5.1f%%  %s  ETA %s   ", bar.c_str(), 100.0 * fraction, label.c_str(),
                 format_duration(eta).c_str());
    std::fflush(stderr);
    drawn_ = true;
  }
  void finish() {
    if (enabled_ && drawn_) std::fprintf(stderr, "\n");
  }

  static std::string format_duration(double seconds) {
    const auto s = static_cast<long long>(seconds + 0.5);
    char buffer[32];
    if (s >= 3600)
      std::snprintf(buffer, sizeof buffer, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
    else
      std::snprintf(buffer, sizeof buffer, "%lldm%02llds", s / 60, s % 60);
    return buffer;
  }

 private:
  bool enabled_;
  std::chrono::steady_clock::time_point start_;
  double first_fraction_ = -1.0;
  bool drawn_ = false;
};

}  // namespace granmix::apps
