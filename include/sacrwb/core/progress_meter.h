// Progress of long commands: a live status line on a terminal, plain periodic lines otherwise
// (logs, CI), both on stderr so stdout stays machine-readable.
#pragma once

#include <chrono>
#include <string>

namespace sacrwb {

class ProgressMeter {
 public:
  // `total` units of work (e.g. episodes); `every_s`: minimum seconds between plain lines.
  ProgressMeter(std::string label, long long total, bool enabled = true, double every_s = 10.0);
  // Reports `done` units finished with a short status text; prints when due.
  void update(long long done, const std::string& status);
  void finish(const std::string& status);

 private:
  std::string label_;
  long long total_;
  bool enabled_, tty_;
  double every_s_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_any_ = false;
};

// Human-readable duration: "42s", "3m05s", "1h02m".
std::string format_duration(double seconds);

}  // namespace sacrwb
