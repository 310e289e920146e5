#include "sacrwb/core/progress_meter.h"

#include <unistd.h>

#include <cstdio>

namespace sacrwb {

std::string format_duration(double s) {
  char buf[32];
  const long long t = static_cast<long long>(s + 0.5);
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%llds", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t % 3600) / 60);
  return buf;
}

ProgressMeter::ProgressMeter(std::string label, long long total, bool enabled, double every_s)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(fileno(stderr)) != 0),
      every_s_(every_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void ProgressMeter::update(long long done, const std::string& status) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since_last = std::chrono::duration<double>(now - last_).count();
  if (!tty_ && printed_any_ && since_last < every_s_ && done < total_) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed / done * (total_ - done) : 0.0;
  std::fprintf(stderr, "%s%s %lld/%lld  %s  elapsed %s  eta %s%s", tty_ ? "\r\033[K" : "",
               label_.c_str(), done, total_, status.c_str(), format_duration(elapsed).c_str(),
               format_duration(eta).c_str(), tty_ ? "" : "\n");
  std::fflush(stderr);
  last_ = now;
  printed_any_ = true;
}

void ProgressMeter::finish(const std::string& status) {
  if (!enabled_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s done  %s  in %s\n", tty_ ? "\r\033[K" : "", label_.c_str(),
               status.c_str(), format_duration(elapsed).c_str());
}

}  // namespace sacrwb
