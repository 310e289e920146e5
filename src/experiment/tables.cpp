#include "tables.h"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <thread>

#include "sacrwb/core/error.h"

namespace sacrwb::experiment {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (b <= text.size()) {
    const std::size_t e = std::min(text.find(',', b), text.size());
    std::string item = text.substr(b, e - b);
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    if (first != std::string::npos) out.push_back(item.substr(first, last - first + 1));
    b = e + 1;
  }
  return out;
}

void check_rv_rates(const std::string& list, const std::string& key) {
  for (const auto& r : split_list(list)) {
    char* end = nullptr;
    const double x = std::strtod(r.c_str(), &end);
    if (r.empty() || *end != '\0' || !(x >= 0.0 && x <= 1.0))
      throw ConfigError("", key, "'" + r + "' is not a number in [0, 1]");
  }
}

std::vector<std::string> eval_columns() {
  return {"seeds",
          "episodes",
          "crossed",
          "collisions",
          "collisions_controlled",
          "collisions_human",
          "cr_pct",
          "cr_lo_pct",
          "cr_hi_pct",
          "awt_s",
          "awt_ci95",
          "delay_s",
          "delay_ci95",
          "delay_crossed_s",
          "delay_crossed_ci95",
          "delay_human_s",
          "delay_human_ci95",
          "delay_controlled_s",
          "delay_controlled_ci95",
          "aql_veh",
          "aql_ci95",
          "throughput_vph",
          "throughput_ci95",
          "service",
          "min_movement_service",
          "shield_rate"};
}

double shield_rate_of(const EvalReport& r) {
  for (const auto& m : r.metrics)
    if (m.key == "shield_rate") return m.mean;
  return -1.0;
}

void write_eval_columns(CsvWriter& out, const EvalReport& r) {
  const double cr = r.crossed ? 100.0 * r.collisions / r.crossed : 0.0;
  out << static_cast<long long>(r.seeds) << static_cast<long long>(r.episodes)
      << static_cast<long long>(r.crossed) << static_cast<long long>(r.collisions)
      << static_cast<long long>(r.collisions_controlled)
      << static_cast<long long>(r.collisions_human) << cr << r.cr_wilson_lo_pct
      << r.cr_wilson_hi_pct;
  for (const char* key : {"awt_s", "delay_s", "delay_crossed_s", "delay_human_s",
                          "delay_controlled_s", "aql_veh", "throughput_vph"}) {
    const MetricSummary& m = r.metric(key);
    out << m.mean << m.ci95;
  }
  // Pooled over every episode: the ratio of the summed counts.
  out << r.by_movement.service() << r.by_movement.min_movement_service();
  const double shield = shield_rate_of(r);
  if (shield >= 0)
    out << shield;
  else
    out << "";  // a controller without a shield
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void parallel_for(std::size_t n, std::size_t jobs, const std::function<void(std::size_t)>& fn) {
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;  // start nothing new
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t j = 1; j < std::max<std::size_t>(1, std::min(jobs, n)); ++j)
    pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace sacrwb::experiment
