// Shared by compare and ablate: comma lists in config values, the evaluation columns of
// their table.csv / table.md files, and their --out directory with its manifest and the
// finished evaluations it keeps (cells/) to resume from (docs/results-files.md).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"
#include "sacrwb/core/csv.h"
#include "sacrwb/core/files.h"
#include "sacrwb/experiment/evaluate.h"

namespace sacrwb::experiment {

// "a, b,c" -> {"a", "b", "c"}; empty items are dropped.
std::vector<std::string> split_list(const std::string& text);
// Throws ConfigError naming `key` unless every item of the comma list is a number in [0, 1]
// (values of world.rv_rate).
void check_rv_rates(const std::string& list, const std::string& key);

// Throws ConfigError naming `key` when an item of the comma list appears twice (two table
// rows that could not be told apart).
void check_unique(const std::vector<std::string>& items, const std::string& key);

// Applies `section.key=value` overrides to a command's own config. A key outside `section`
// or unknown is refused naming the keys it takes (`sacrwb config SECTION` lists them);
// `hint(key)` may add where such a key belongs instead.
void apply_section_overrides(const std::vector<std::string>& overrides, const config::Visit& visit,
                             const std::string& command, const std::string& section,
                             const std::function<std::string(const std::string&)>& hint);

// A command's own config: the TOML file at `path` (empty: the defaults), then its `--set`
// overrides (apply_section_overrides), then every range checked.
void load_command_config(const std::string& path, const std::vector<std::string>& overrides,
                         const config::Visit& visit, const std::string& command,
                         const std::string& section,
                         const std::function<std::string(const std::string&)>& hint);

// "compare.demands = "low" there, "high" here; ..." for the keys whose values differ between
// two resolved configs ("" when none does).
std::string config_differences(const std::vector<config::KeyDoc>& theirs,
                               const std::vector<config::KeyDoc>& ours);
// The same for `text`, an existing config.toml read into `theirs` (a fresh config of the same
// kind), so that a file whose comments changed still resumes; says so when it does not load.
std::string config_text_differences(const std::string& text, const config::Visit& theirs,
                                    const config::Visit& ours);

// CSV text with CsvWriter's formatting (10 significant digits), for files written atomically.
class CsvText {
 public:
  CsvText() { out_.precision(10); }
  void header(const std::vector<std::string>& columns);
  CsvText& operator<<(double v);
  CsvText& operator<<(long long v);
  CsvText& operator<<(int v) { return *this << static_cast<long long>(v); }
  CsvText& operator<<(const std::string& v);
  CsvText& operator<<(const char* v) { return *this << std::string(v); }
  void end_row();
  std::string str() const { return out_.str(); }

 private:
  void sep();
  std::ostringstream out_;
  bool row_started_ = false;
};

// seeds .. shield_rate, in the order of docs/results-files.md.
std::vector<std::string> eval_columns();
void write_eval_columns(CsvText& out, const EvalReport& r);
// The fraction of decisions a learned policy's shield changed, or -1 without a shield.
double shield_rate_of(const EvalReport& r);

// Fixed decimals, for Markdown tables.
std::string fixed(double v, int decimals);

// fn(i) for i in [0, n) on a ThreadTeam of min(jobs, n) members (the caller one of them), each
// taking the next i; the first exception stops new tasks and is rethrown after every started
// task finished.
void parallel_for(std::size_t n, std::size_t jobs, const std::function<void(std::size_t)>& fn);

// What an evaluation read from a file, for a cell's description: the fingerprint of a small
// file's bytes, the size and modification time of a large one (a checkpoint), "" for none.
std::string file_identity(const std::string& path);
// The running program's own identity (the size and modification time of its executable): a
// rebuilt binary, whose results may differ, never reuses the cells of another build.
std::string build_identity();

// The --out directory of compare and ablate. Opening it refuses a directory made by another
// command or another config (unless `overwrite`, which removes the old results first), and
// writes config.toml and a "running" manifest, so an unwritable --out fails before the first
// evaluation. Each finished evaluation is kept as DIR/cells/KEY.txt (KEY from its
// description), so the same command run again reuses it instead of evaluating again.
class ResultsDir {
 public:
  // `differences(text)`: how an existing config.toml's text differs from this configuration
  // ("" when it is the same configuration).
  ResultsDir(const std::string& dir, const std::string& command, const std::string& config_toml,
             const std::function<std::string(const std::string&)>& differences, bool overwrite);
  const std::filesystem::path& path() const { return dir_; }
  // The kept evaluation of `description`, when it was kept whole.
  std::optional<EvalReport> finished_cell(const std::string& description) const;
  // Safe from several threads (every description has a file of its own).
  void keep_cell(const std::string& description, const EvalReport& report) const;
  // Writes DIR/`file` atomically (folders made as needed) and lists it in the manifest.
  void write(const std::string& file, const std::string& bytes);
  // Removes the cells of no description in `kept`, marks the manifest finished.
  void finish(const std::vector<std::string>& kept);

 private:
  std::filesystem::path cell_path(const std::string& description) const;
  std::filesystem::path dir_;
  ResultsManifest manifest_;
};

// "compare: 13 of 24 evaluations already done in OUT, resuming" (nothing when none was).
std::string resume_note(const std::string& label, std::size_t done, std::size_t total,
                        const std::string& dir);

}  // namespace sacrwb::experiment
