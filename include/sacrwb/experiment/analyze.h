// Analyses of a trained run's risk predictor (paper section IV-E), torch-free interface:
// the attention maps of one stored sequence and the risk as the last action is swept.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace sacrwb::experiment {

struct AttentionReport {
  std::string out_dir;
  std::int64_t sample = 0, valid_steps = 0, layers = 0, heads = 0;
  double risk = 0;
  // Mean weight the last query gives each key, per layer (averaged over heads).
  std::vector<std::vector<double>> last_query_weights;
};

// Writes RUN/analysis/attention_l{L}_h{H}_{raw,bias,biased,weights}.csv (N x N, row = query)
// for stored risk sequence `sample` (< 0: the first one with a full history).
AttentionReport analyze_attention(const std::string& run_dir, std::int64_t sample);

struct SensitivityReport {
  std::string path;
  std::vector<std::pair<double, double>> curve;  // (last acceleration m/s^2, P(collision))
};

// Takes the stored risk sequence the predictor rates riskiest among those where the ego is
// still at least 15 m before the line (any, if none is), sweeps its last action from -3 to
// +3 m/s^2 and writes RUN/analysis/sensitivity.csv.
SensitivityReport analyze_sensitivity(const std::string& run_dir, std::int64_t points = 13);

}  // namespace sacrwb::experiment
