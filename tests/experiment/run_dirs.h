// Helpers of the tests that train and compare runs: a fresh scratch directory, and the rows of
// a run's metrics.csv without the wall-clock columns (what two equal runs must share).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "sacrwb/core/csv.h"

namespace sacrwb::experiment::test_runs {

inline std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  std::filesystem::remove_all(dir);
  return dir;
}

inline std::vector<std::string> deterministic_rows(const std::string& dir) {
  const CsvTable t = read_csv(dir + "/metrics.csv");
  std::vector<std::string> rows;
  for (const auto& r : t.rows) {
    std::string s;
    for (std::size_t c = 0; c < r.size(); ++c)
      if (t.header[c] != "wall_s" && t.header[c] != "steps_per_s") s += r[c] + ",";
    rows.push_back(s);
  }
  return rows;
}

}  // namespace sacrwb::experiment::test_runs
