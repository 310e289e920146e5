#include "tables.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>

#include "sacrwb/core/error.h"
#include "sacrwb/core/thread_team.h"
#include "sacrwb/sim/metric_table.h"

namespace sacrwb::experiment {
namespace fs = std::filesystem;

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

void check_unique(const std::vector<std::string>& items, const std::string& key) {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (std::find(items.begin(), items.begin() + static_cast<std::ptrdiff_t>(i), items[i]) !=
        items.begin() + static_cast<std::ptrdiff_t>(i))
      throw ConfigError("", key,
                        "'" + items[i] + "' appears twice (its rows could not be told apart)");
}

void apply_section_overrides(const std::vector<std::string>& overrides, const config::Visit& visit,
                             const std::string& command, const std::string& section,
                             const std::function<std::string(const std::string&)>& hint) {
  std::vector<std::string> keys;
  for (const auto& k : config::describe(visit)) keys.push_back(k.key);
  for (const auto& a : overrides) {
    const std::string key = a.substr(0, a.find('='));
    if (a.find('=') != std::string::npos && !key.empty() &&
        std::find(keys.begin(), keys.end(), key) == keys.end()) {
      std::string list;
      for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
      const std::string where = hint ? hint(key) : std::string();
      throw ConfigError("--set", key,
                        "`sacrwb " + command + " --set` takes only " + section +
                            ".KEY=VALUE keys (" + list + "; `sacrwb config " + section +
                            "` lists them)" + (where.empty() ? "" : "; " + where));
    }
    config::apply_override(a, visit);
  }
}

void load_command_config(const std::string& path, const std::vector<std::string>& overrides,
                         const config::Visit& visit, const std::string& command,
                         const std::string& section,
                         const std::function<std::string(const std::string&)>& hint) {
  if (!path.empty()) config::load_toml_file(path, visit);
  apply_section_overrides(overrides, visit, command, section, hint);
  config::check_ranges(visit);
}

std::string config_text_differences(const std::string& text, const config::Visit& theirs,
                                    const config::Visit& ours) {
  try {
    config::load_toml_string(text, "config.toml", theirs);
  } catch (const Error& e) {
    return std::string("its config.toml does not load: ") + e.what();
  }
  return config_differences(config::describe(theirs), config::describe(ours));
}

std::string config_differences(const std::vector<config::KeyDoc>& theirs,
                               const std::vector<config::KeyDoc>& ours) {
  constexpr std::size_t kShown = 3;  // enough to see why, short enough for one line
  std::vector<std::string> diffs;
  for (const auto& o : ours) {
    const auto t = std::find_if(theirs.begin(), theirs.end(),
                                [&](const config::KeyDoc& k) { return k.key == o.key; });
    if (t == theirs.end() || t->value != o.value)
      diffs.push_back(o.key + " = " + (t == theirs.end() ? "(none)" : t->value) + " there, " +
                      o.value + " here");
  }
  std::string out;
  for (std::size_t i = 0; i < std::min(diffs.size(), kShown); ++i)
    out += (i ? "; " : "") + diffs[i];
  if (diffs.size() > kShown) out += "; and " + std::to_string(diffs.size() - kShown) + " more";
  return out;
}

void CsvText::sep() {
  if (row_started_) out_ << ',';
  row_started_ = true;
}

void CsvText::header(const std::vector<std::string>& columns) {
  for (const auto& c : columns) *this << c;
  end_row();
}

CsvText& CsvText::operator<<(double v) {
  sep();
  out_ << v;
  return *this;
}

CsvText& CsvText::operator<<(long long v) {
  sep();
  out_ << v;
  return *this;
}

CsvText& CsvText::operator<<(const std::string& v) {
  sep();
  out_ << v;
  return *this;
}

void CsvText::end_row() {
  out_ << '\n';
  row_started_ = false;
}

namespace {

// The metrics the tables give with their 95 % interval (its column: sim::interval_column).
const std::vector<const char*>& metrics_with_interval() {
  static const std::vector<const char*> keys = {
      "awt_s",   "delay_s",       "delay_crossed_s", "delay_human_s", "delay_controlled_s",
      "aql_veh", "throughput_vph"};
  return keys;
}

}  // namespace

std::vector<std::string> eval_columns() {
  std::vector<std::string> out = {
      "seeds",  "episodes",  "crossed",  "collisions", "collisions_controlled", "collisions_human",
      "cr_pct", "cr_lo_pct", "cr_hi_pct"};
  for (const char* key : metrics_with_interval()) {
    out.push_back(key);
    out.push_back(sim::interval_column(key));
  }
  for (const char* key : {"service", "min_movement_service", "shield_rate"}) out.push_back(key);
  return out;
}

double shield_rate_of(const EvalReport& r) {
  for (const auto& m : r.metrics)
    if (m.key == "shield_rate") return m.mean;
  return -1.0;
}

void write_eval_columns(CsvText& out, const EvalReport& r) {
  const double cr = r.crossed ? 100.0 * r.collisions / r.crossed : 0.0;
  out << static_cast<long long>(r.seeds) << static_cast<long long>(r.episodes)
      << static_cast<long long>(r.crossed) << static_cast<long long>(r.collisions)
      << static_cast<long long>(r.collisions_controlled)
      << static_cast<long long>(r.collisions_human) << cr << r.cr_wilson_lo_pct
      << r.cr_wilson_hi_pct;
  for (const char* key : metrics_with_interval()) {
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
  auto worker = [&](int) {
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
  // Tasks of seconds: the caller, done with its own, sleeps while the others finish theirs.
  ThreadTeam team(static_cast<int>(std::max<std::size_t>(1, std::min(jobs, n))),
                  ThreadTeam::Wait::kSleep);
  team.run(worker);
  if (error) std::rethrow_exception(error);
}

namespace {

// Files up to this size are told apart by their bytes, larger ones (checkpoints) by their size
// and modification time, which is cheaper than reading tens of MB per evaluation.
constexpr std::uintmax_t kFingerprintMaxBytes = 4u << 20;

// Doubles that read back to the same bits: 17 significant digits, and the sign of a NaN kept
// (CsvWriter prints "-nan" for one).
std::string exact(double v) {
  if (std::isnan(v)) return std::signbit(v) ? "-nan" : "nan";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool parse_exact(const std::string& text, double& v) {
  if (text == "nan" || text == "-nan") {
    v = std::copysign(std::nan(""), text[0] == '-' ? -1.0 : 1.0);
    return true;
  }
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0';
}

bool parse_int(const std::string& text, std::int64_t& v) {
  char* end = nullptr;
  v = std::strtoll(text.c_str(), &end, 10);
  return !text.empty() && *end == '\0';
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

constexpr const char* kCellHeader = "# sacrwb: one finished evaluation, reused by the same command";
constexpr const char* kCellSeparator = "\n---\n";

std::string cell_text(const std::string& description, const EvalReport& r) {
  std::ostringstream o;
  o << kCellHeader << "\n" << description << kCellSeparator;
  o << "controller " << r.controller << "\ndemand " << r.demand << "\nlayout " << r.layout
    << "\nnetwork " << r.network << "\n";
  o << "counts " << r.collisions << " " << r.crossed << " " << r.collisions_controlled << " "
    << r.collisions_human << "\n";
  o << "wilson " << exact(r.cr_wilson_lo_pct) << " " << exact(r.cr_wilson_hi_pct) << "\n";
  o << "long_waits " << r.long_wait_episodes << " " << r.long_waits << " "
    << exact(r.longest_wait_s) << "\n";
  o << "protocol " << r.seeds << " " << r.episodes << " " << r.steps << "\n";
  o << "wall_s " << exact(r.wall_s) << "\ndemand_vph " << exact(r.demand_vph) << "\n";
  o << "arrived";
  for (const auto n : r.by_movement.arrived) o << " " << n;
  o << "\nmovement_crossed";
  for (const auto n : r.by_movement.crossed) o << " " << n;
  o << "\n";
  for (const auto& m : r.metrics)
    o << "metric " << m.key << " " << exact(m.mean) << " " << exact(m.ci95) << "\n";
  for (const auto& p : r.series)
    o << "series " << exact(p.t_s) << " " << exact(p.demand_vph) << " " << exact(p.awt_s) << " "
      << exact(p.aql_veh) << " " << exact(p.queue_veh) << "\n";
  o << "end\n";
  return o.str();
}

// The report of a cell file written by cell_text for `description`; nullopt for anything else.
std::optional<EvalReport> parse_cell(const std::string& text, const std::string& description) {
  const std::string head = std::string(kCellHeader) + "\n" + description + kCellSeparator;
  if (text.compare(0, head.size(), head) != 0) return std::nullopt;
  EvalReport r;
  std::istringstream in(text.substr(head.size()));
  bool ended = false;
  for (std::string line; std::getline(in, line);) {
    if (ended) return std::nullopt;
    const auto sp = line.find(' ');
    const std::string key = line.substr(0, sp);
    const std::string rest = sp == std::string::npos ? "" : line.substr(sp + 1);
    const std::vector<std::string> w = words(rest);
    auto ints = [&](std::initializer_list<std::int64_t*> out) {
      if (w.size() != out.size()) return false;
      std::size_t i = 0;
      for (auto* p : out)
        if (!parse_int(w[i++], *p)) return false;
      return true;
    };
    auto reals = [&](std::size_t first, std::initializer_list<double*> out) {
      if (w.size() != first + out.size()) return false;
      std::size_t i = first;
      for (auto* p : out)
        if (!parse_exact(w[i++], *p)) return false;
      return true;
    };
    auto movements = [&](std::array<std::int64_t, sim::kNumMovements>& out) {
      if (w.size() != out.size()) return false;
      for (std::size_t i = 0; i < out.size(); ++i)
        if (!parse_int(w[i], out[i])) return false;
      return true;
    };
    bool ok = true;
    if (key == "controller") {
      r.controller = rest;
    } else if (key == "demand") {
      r.demand = rest;
    } else if (key == "layout") {
      r.layout = rest;
    } else if (key == "network") {
      r.network = rest;
    } else if (key == "counts") {
      ok = ints({&r.collisions, &r.crossed, &r.collisions_controlled, &r.collisions_human});
    } else if (key == "wilson") {
      ok = reals(0, {&r.cr_wilson_lo_pct, &r.cr_wilson_hi_pct});
    } else if (key == "long_waits") {
      ok = w.size() == 3 && parse_int(w[0], r.long_wait_episodes) &&
           parse_int(w[1], r.long_waits) && reals(2, {&r.longest_wait_s});
    } else if (key == "protocol") {
      ok = ints({&r.seeds, &r.episodes, &r.steps});
    } else if (key == "wall_s") {
      ok = reals(0, {&r.wall_s});
    } else if (key == "demand_vph") {
      ok = reals(0, {&r.demand_vph});
    } else if (key == "arrived") {
      ok = movements(r.by_movement.arrived);
    } else if (key == "movement_crossed") {
      ok = movements(r.by_movement.crossed);
    } else if (key == "metric") {
      MetricSummary m;
      ok = !w.empty() && reals(1, {&m.mean, &m.ci95});
      if (ok) m.key = w[0];
      r.metrics.push_back(m);
    } else if (key == "series") {
      SeriesPoint p;
      ok = reals(0, {&p.t_s, &p.demand_vph, &p.awt_s, &p.aql_veh, &p.queue_veh});
      r.series.push_back(p);
    } else if (key == "end" && rest.empty()) {
      ended = true;
    } else {
      ok = false;
    }
    if (!ok) return std::nullopt;
  }
  if (!ended) return std::nullopt;
  return r;
}

std::string hex16(const std::string& fp) { return fp.substr(fp.find(':') + 1); }

}  // namespace

std::string file_identity(const std::string& path) {
  std::error_code ec;
  if (path.empty() || !fs::is_regular_file(path, ec)) return "";
  const auto size = fs::file_size(path, ec);
  if (!ec && size <= kFingerprintMaxBytes) return fingerprint(read_file(path));
  const auto mtime = fs::last_write_time(path, ec).time_since_epoch().count();
  return "size " + std::to_string(size) + " mtime " + std::to_string(mtime);
}

std::string build_identity() {
  static const std::string identity = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (ec) return std::string("unknown");
    const auto size = fs::file_size(exe, ec);
    const auto mtime = fs::last_write_time(exe, ec).time_since_epoch().count();
    return exe.filename().string() + " size " + std::to_string(size) + " mtime " +
           std::to_string(mtime);
  }();
  return identity;
}

ResultsDir::ResultsDir(const std::string& dir, const std::string& command,
                       const std::string& config_toml,
                       const std::function<std::string(const std::string&)>& differences,
                       bool overwrite)
    : dir_(dir) {
  std::optional<ResultsManifest> old;
  if (overwrite) {
    remove_results(dir);  // kept evaluations too: --overwrite starts over
  } else if (!results_dir_maker(dir).command.empty()) {
    refuse_foreign_results_dir(dir, command, "use another --out, or --overwrite to replace them");
    const fs::path cfg = dir_ / "config.toml";
    const std::string diff =
        fs::exists(cfg) ? differences(read_file(cfg.string())) : "it has no config.toml";
    if (!diff.empty())
      throw InputError(dir + " holds `sacrwb " + command + "` results of another config (" + diff +
                       "); the command that made them resumes them, --overwrite replaces them, "
                       "or use another --out");
    old = read_results_manifest(dir);
  }
  // The first writes: a directory that cannot be made or written fails here, not after hours
  // of evaluations.
  try {
    fs::create_directories(dir_ / "cells");
  } catch (const fs::filesystem_error& e) {
    throw InputError("--out: cannot create " + dir + " (" + e.code().message() + ")");
  }
  manifest_.command = command;
  // Files of the same config that still hold what was written keep their entries, so a
  // finished directory stays reportable while the command runs again.
  if (old)
    for (const auto& [name, fp] : old->files) {
      std::error_code ec;
      if (name != "config.toml" && fs::is_regular_file(dir_ / name, ec) &&
          fingerprint(read_file((dir_ / name).string())) == fp)
        manifest_.set(name, fp);
    }
  try {
    write("config.toml", config_toml);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(std::string("--out: ") + e.what());
  }
}

fs::path ResultsDir::cell_path(const std::string& description) const {
  return dir_ / "cells" / (hex16(fingerprint(description)) + ".txt");
}

std::optional<EvalReport> ResultsDir::finished_cell(const std::string& description) const {
  const fs::path p = cell_path(description);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  return parse_cell(read_file(p.string()), description);
}

void ResultsDir::keep_cell(const std::string& description, const EvalReport& report) const {
  write_text_atomically(cell_path(description).string(), cell_text(description, report));
}

void ResultsDir::write(const std::string& file, const std::string& bytes) {
  const fs::path p = dir_ / file;
  fs::create_directories(p.parent_path());
  write_file_atomically(p.string(), bytes);
  manifest_.set(file, fingerprint(bytes));
  write_results_manifest(dir_.string(), manifest_);
}

void ResultsDir::finish(const std::vector<std::string>& kept) {
  std::vector<fs::path> keep;
  for (const auto& d : kept) keep.push_back(cell_path(d));
  std::vector<fs::path> stale;
  for (const auto& e : fs::directory_iterator(dir_ / "cells"))
    if (std::find(keep.begin(), keep.end(), e.path()) == keep.end()) stale.push_back(e.path());
  for (const auto& p : stale) fs::remove_all(p);
  manifest_.finished = true;
  write_results_manifest(dir_.string(), manifest_);
}

std::string resume_note(const std::string& label, std::size_t done, std::size_t total,
                        const std::string& dir) {
  if (done == 0) return "";
  return label + ": " + std::to_string(done) + " of " + std::to_string(total) +
         " evaluations already done in " + dir +
         (done == total ? "; writing the tables" : ", resuming");
}

}  // namespace sacrwb::experiment
