// Figures made only from the result files of docs/results-files.md (a training run, a
// `compare` or an `ablate` directory), so any such directory can be re-plotted. Each figure is
// a gnuplot script (kept next to the images so users can edit it) rendered to PNG and SVG.
// Torch-free.
#pragma once

#include <string>
#include <vector>

namespace sacrwb::report {

// The figures whose input files exist in `dir`, in the order of the figure table of
// docs/results-files.md (names such as "training_reward", "attention_bias").
std::vector<std::string> available_figures(const std::string& dir);

// The input files figure `name` reads from `dir` (empty when it cannot be made there); throws
// Error for a name not in the figure table.
std::vector<std::string> figure_inputs(const std::string& dir, const std::string& name);

// What make_figures writes for each available figure (NAME.dat, NAME.gp), built from the
// result files alone, without gnuplot. Throws Error naming the file on malformed input.
struct FigureText {
  std::string name, data, script;
};
std::vector<FigureText> figure_texts(const std::string& dir);

// Writes FIGURES/NAME.gp, NAME.dat, NAME.png and NAME.svg for every available figure, where
// FIGURES is `figures_dir`, or DIR/figures when it is empty; returns the names made. Throws
// Error naming the file on malformed input, when gnuplot is not on PATH, and with gnuplot's
// output when it fails.
std::vector<std::string> make_figures(const std::string& dir, const std::string& figures_dir = "");

// "gnuplot 5.4 patchlevel 4" or similar; throws Error when gnuplot is not on PATH.
std::string gnuplot_version();

}  // namespace sacrwb::report
