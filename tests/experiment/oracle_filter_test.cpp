// The oracle filter (shield.mode = "oracle", src/experiment/oracle_filter.h): its choice among
// candidates on hand-made shares, what it does to a policy that drives into its foes, and
// where it refuses to run.
#include "oracle_filter.h"

#include <gtest/gtest.h>

#include "sacrwb/core/error.h"
#include "sacrwb/experiment/train_config.h"

namespace sacrwb::experiment {
namespace {

TEST(OracleFilter, TakesTheLowestShareAndBreaksTiesNearestThePolicysAction) {
  // The policy's own action first, then risk.candidates.
  const std::vector<float> cands{0.3f, -1.0f, -0.5f, 0.0f, 0.5f, 1.0f};
  // Its action safe in every future: kept, though braking is as safe.
  EXPECT_EQ(OracleFilter::choose(cands, {0.0, 0.0, 0.0, 0.0, 0.5, 1.0}, 0.3f), 0);
  // Unsafe: of the two safe candidates, -0.5 is nearer 0.3 than -1.
  EXPECT_EQ(OracleFilter::choose(cands, {0.5, 0.0, 0.0, 0.5, 1.0, 1.0}, 0.3f), 2);
  // None safe: the lowest share wins over the nearest.
  EXPECT_EQ(OracleFilter::choose(cands, {1.0, 0.5, 1.0, 1.0, 1.0, 1.0}, 0.3f), 1);
  // All equal: the policy's action (distance 0).
  EXPECT_EQ(OracleFilter::choose(cands, std::vector<double>(6, 0.5), 0.3f), 0);
  // 0 and 0.5 are equally near 0.25 and equally unsafe: the earlier one (0) is taken.
  EXPECT_EQ(OracleFilter::choose({0.25f, 0.0f, 0.5f}, {1.0, 0.5, 0.5}, 0.25f), 1);
  EXPECT_THROW(OracleFilter::choose(cands, {0.0}, 0.3f), Error);
}

TrainConfig oracle_config() {
  TrainConfig cfg;
  cfg.scenario.demand.profile = "high";
  cfg.scenario.world.mode = sim::WorldMode::kTest;
  cfg.env.episode_steps = 150;
  cfg.env.shield.mode = env::ShieldMode::kOracle;
  cfg.validate();
  return cfg;
}

// Every agent at full throttle, always: it collides at high demand. Behind the oracle it
// collides far less, though not never: its branches go on with the same policy after the one
// decision judged, so a vehicle that collides in every branch whatever it does now keeps its
// action (18 collisions unfiltered, 6 behind the oracle).
TEST(OracleFilter, AFullThrottlePolicyCollidesFarLessBehindIt) {
  const TrainConfig cfg = oracle_config();
  const PolicyFunction full{env::obs_dim(cfg.env.obs), [](const float*, std::int64_t n) {
                              return std::vector<float>(static_cast<std::size_t>(n), 1.0f);
                            }};
  std::int64_t unfiltered = 0, filtered = 0, judged = 0, changed_share = 0;
  for (std::uint64_t seed : {11u, 12u}) {
    TrainConfig plain = cfg;
    plain.env.shield.mode = env::ShieldMode::kOff;
    TrainingEnv te(plain, sim::BackendKind::kBuiltin);
    te.reset(seed);
    while (!te.env.done())
      te.step(std::vector<float>(static_cast<std::size_t>(te.env.num_agents()), 1.0f));
    unfiltered += te.env.backend().metrics().collisions;

    OracleFilter oracle(cfg, full);
    const OracleFilter::Episode e = oracle.run(seed);
    filtered += e.metrics.collisions;
    for (const auto& [key, value] : e.figures) {
      if (key == "oracle_judged") judged += static_cast<std::int64_t>(value);
      if (key == "shield_rate") changed_share += value > 0 ? 1 : 0;
    }
  }
  EXPECT_GE(unfiltered, 6);
  EXPECT_LE(filtered * 2, unfiltered) << unfiltered << " collisions unfiltered";
  EXPECT_GT(judged, 0);
  EXPECT_EQ(changed_share, 2);
}

TEST(OracleFilter, RunsOnOneBuiltInIntersectionForASacPolicyAndTrainsNothing) {
  TrainConfig cfg = oracle_config();
  EXPECT_NO_THROW(check_oracle_filter(cfg, sim::BackendKind::kBuiltin));
  EXPECT_THROW(check_oracle_filter(cfg, sim::BackendKind::kSumo), ConfigError);
  TrainConfig grid = cfg;
  grid.scenario.network.rows = 2;
  EXPECT_THROW(check_oracle_filter(grid, sim::BackendKind::kBuiltin), ConfigError);
  TrainConfig wang = cfg;
  wang.algorithm = "wang";
  EXPECT_THROW(check_oracle_filter(wang, sim::BackendKind::kBuiltin), ConfigError);
  // Training, the vector environment and the Python module all build a TrainingEnv.
  EXPECT_THROW(TrainingEnv(cfg, sim::BackendKind::kBuiltin), ConfigError);
}

}  // namespace
}  // namespace sacrwb::experiment
