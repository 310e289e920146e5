// The result files `report` reads (docs/results-files.md): a results directory is built from
// the input, then read as `report --no-figures` does and as make_figures does before it calls
// gnuplot. Every failure must be an InputError (exit 2).
//
// Input: records of one byte naming the file (an index into kFiles), a 2-byte little-endian
// length and that many bytes of content.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "sacrwb/core/error.h"
#include "sacrwb/report/figures.h"
#include "sacrwb/report/report.h"

namespace fs = std::filesystem;

namespace {

constexpr const char* kFiles[] = {"metrics.csv",
                                  "eval.json",
                                  "table.csv",
                                  "config.toml",
                                  "curves/full.csv",
                                  "curves/no-bias.csv",
                                  "ramp/fcfs.csv",
                                  "analysis/attention_l0_h0_raw.csv",
                                  "analysis/attention_l0_h0_biased.csv",
                                  "analysis/attention_l0_h0_bias.csv",
                                  "analysis/sensitivity.csv",
                                  "analysis/full/sensitivity.csv",
                                  "analysis/risk_eval_reliability.csv",
                                  "analysis/risk_eval_sensitivity.csv",
                                  "runs/full-s1/config.toml"};
constexpr std::size_t kNumFiles = sizeof(kFiles) / sizeof(kFiles[0]);

const fs::path& scratch() {
  static const fs::path dir =
      fs::temp_directory_path() / ("sacrwb-fuzz-results-" + std::to_string(::getpid()));
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = scratch();
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  std::size_t at = 0;
  while (at + 3 <= size) {
    const std::size_t file = data[at] % kNumFiles;
    std::size_t len = data[at + 1] | (static_cast<std::size_t>(data[at + 2]) << 8);
    at += 3;
    len = std::min(len, size - at);
    const fs::path path = dir / kFiles[file];
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        << std::string(reinterpret_cast<const char*>(data) + at, len);
    at += len;
  }
  try {
    sacrwb::report::ReportOptions options;
    options.dirs = {dir.string()};
    options.with_figures = false;
    sacrwb::report::render_report(options);
  } catch (const sacrwb::InputError&) {
  }
  try {
    sacrwb::report::figure_texts(dir.string());
  } catch (const sacrwb::InputError&) {
  }
  return 0;
}
