// Pieces shared by the SAC and Wang training loops.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sacrwb/experiment/train.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {

const std::vector<std::string>& metric_columns();
void write_text_atomically(const std::filesystem::path& path, const std::string& text);
// Keeps the header and the rows of the first `episodes` episodes (a resumed run rewrites
// later rows, which a crash or stop may have left behind).
void truncate_metrics(const std::filesystem::path& path, std::int64_t episodes);
TrainSummary train_wang(const TrainConfig& cfg, const TrainOptions& options);

}  // namespace sacrwb::experiment
