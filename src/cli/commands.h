// The sacrwb command line: one function per subcommand, registered on a CLI11 app.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace sacrwb::cli {

// Exit codes: 0 success, 1 runtime failure, 2 bad input (flags, values, config files).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Registers a subcommand; the returned callback runs it after parsing.
using Runner = std::function<int()>;
Runner add_simulate(CLI::App& app);
Runner add_config(CLI::App& app);
Runner add_train(CLI::App& app);
Runner add_eval(CLI::App& app);
Runner add_export(CLI::App& app);
Runner add_analyze(CLI::App& app);
Runner add_compare(CLI::App& app);
Runner add_crosscheck(CLI::App& app);
Runner add_ablate(CLI::App& app);
Runner add_report(CLI::App& app);
Runner add_replay(CLI::App& app);
Runner add_launch(CLI::App& app);

int main_entry(int argc, char** argv);

// Checks of numeric flags, run on the text before conversion (a failure is a usage error, exit
// 2). They exist because CLI11's Range lets "nan" through, an unsigned option takes "-1" as
// 2^64 - 1, and its integer conversion reads "0x10" as hex and clamps an overflow. Integers are
// plain decimal (no sign '+', no leading zero); main_entry gives every integer option without a
// range of its own that rule too.
CLI::Validator integer_in(long long lo, long long hi);
CLI::Validator positive_seconds();     // finite and > 0
CLI::Validator nonnegative_seconds();  // finite and >= 0
CLI::Validator positive_number();      // finite and > 0
CLI::Validator seed_range();           // [0, 2^63 - 1]
// Transforms of input paths: a relative path missing from the working directory is looked up in
// the data search path (core/data_path.h), where an installed sacrwb keeps its shipped models
// and configs; a demand preset's name stays as it is.
std::string input_path(std::string path);
std::string demand_input(std::string demand);
inline constexpr long long kMaxRanks = 1024;
inline constexpr long long kMaxThreads = 1024;
// Decision steps of one episode: 10^7 is 116 days at the default 1 s per step, far past any
// episode worth running (a replay's page limit stops much earlier).
inline constexpr long long kMaxDecisionSteps = 10'000'000;
// Seeds and episodes per seed of one evaluation.
inline constexpr long long kMaxEvalSeeds = 100'000;
inline constexpr long long kMaxEvalEpisodes = 100'000;
inline constexpr long long kMaxMinCrossed = 1'000'000'000;

}  // namespace sacrwb::cli
