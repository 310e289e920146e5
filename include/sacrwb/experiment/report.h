// Figures and the HTML report, made only from the result files of docs/results-files.md (a
// training run, a `compare` or an `ablate` directory), so any such directory can be re-plotted.
// Figures are gnuplot scripts (kept next to the images so users can edit them) rendered to PNG
// and SVG; the report is one self-contained HTML file. Torch-free.
#pragma once

#include <string>
#include <vector>

namespace sacrwb::experiment {

// What wrote a results directory.
enum class ResultKind { kRun, kCompare, kAblation };

// "run", "compare" or "ablation".
const char* to_string(ResultKind kind);

// The kind of a results directory, from the files it holds; throws ConfigError naming the
// directory when it is missing or none of the known kinds.
ResultKind result_kind(const std::string& dir);

// The figures whose input files exist in `dir`, in the order of the figure table of
// docs/results-files.md (names such as "training_reward", "attention_bias").
std::vector<std::string> available_figures(const std::string& dir);

// The input files figure `name` reads from `dir` (empty when it cannot be made there); throws
// Error for a name not in the figure table.
std::vector<std::string> figure_inputs(const std::string& dir, const std::string& name);

// Writes FIGURES/NAME.gp, NAME.dat, NAME.png and NAME.svg for every available figure, where
// FIGURES is `figures_dir`, or DIR/figures when it is empty; returns the names made. Throws
// Error naming the file on malformed input, when gnuplot is not on PATH, and with gnuplot's
// output when it fails.
std::vector<std::string> make_figures(const std::string& dir, const std::string& figures_dir = "");

// "gnuplot 5.4 patchlevel 4" or similar; throws Error when gnuplot is not on PATH.
std::string gnuplot_version();

struct ReportOptions {
  std::vector<std::string> dirs;  // results directories, reported in this order
  std::string out_path = "report.html";
  std::string title = "sacrwb report";
  // false: figures missing from DIR/figures are made in a temporary folder, leaving DIR as it
  // is (for read-only or shared results).
  bool save_figures = true;
};

// The report as one HTML document: per directory its kind, tables, figures (made when missing
// or older than their inputs) and configs, then the software versions. Throws ConfigError for
// a directory of no known kind.
std::string render_report(const ReportOptions& options);

// render_report written to options.out_path; returns the path written.
std::string write_report(const ReportOptions& options);

// Text made safe for HTML element content and attribute values.
std::string html_escape(const std::string& text);

// Standard base64 (RFC 4648) with padding, for data: URIs.
std::string base64_encode(const std::string& bytes);

// One "name: version" line each for LibTorch, the compiler and the BLAS in use (defined in
// blas_check.cpp, the one torch-aware source of this API).
std::string software_versions();

}  // namespace sacrwb::experiment
