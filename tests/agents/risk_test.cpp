#include "sacrwb/agents/risk.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sacrwb/core/bool_buffer.h"
#include "sacrwb/nn/risk_transformer.h"

namespace sacrwb::agents {
namespace {

TEST(RecencyBias, MatchesTheFormula) {
  const torch::Tensor b = nn::recency_bias(10, 0.2);
  ASSERT_EQ(b.size(0), 10);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      EXPECT_NEAR(b[i][j].item<float>(), 0.2 * (j - 9), 1e-6) << i << "," << j;
}

// One head, N = 3, d_k = 2, the first key padded.
TEST(BiasedAttention, EqualsTheHandComputation) {
  const torch::Tensor q =
      torch::tensor({{1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}}).view({1, 1, 3, 2});
  const torch::Tensor k =
      torch::tensor({{9.0f, 9.0f}, {1.0f, 0.0f}, {0.0f, 2.0f}}).view({1, 1, 3, 2});
  const torch::Tensor v =
      torch::tensor({{5.0f, 5.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}}).view({1, 1, 3, 2});
  const torch::Tensor valid = torch::tensor({false, true, true}).view({1, 3});
  const double beta = 0.5;
  nn::AttentionMap map;
  const torch::Tensor out = nn::biased_attention(q, k, v, nn::recency_bias(3, beta), valid, &map);
  const double s = 1.0 / std::sqrt(2.0);
  const float qv[3][2] = {{1, 0}, {0, 1}, {1, 1}};
  const float kv[3][2] = {{9, 9}, {1, 0}, {0, 2}};
  for (int i = 0; i < 3; ++i) {
    // Scores of the two valid keys j = 1, 2 with bias beta (j - 2).
    double sc[3];
    for (int j = 1; j < 3; ++j)
      sc[j] = (qv[i][0] * kv[j][0] + qv[i][1] * kv[j][1]) * s + beta * (j - 2);
    const double z = std::exp(sc[1]) + std::exp(sc[2]);
    const double w1 = std::exp(sc[1]) / z, w2 = std::exp(sc[2]) / z;
    EXPECT_NEAR(map.weights[0][0][i][0].item<float>(), 0.0, 1e-7);
    EXPECT_NEAR(map.weights[0][0][i][1].item<float>(), w1, 1e-5);
    EXPECT_NEAR(map.weights[0][0][i][2].item<float>(), w2, 1e-5);
    EXPECT_NEAR(out[0][0][i][0].item<float>(), w1 * 1.0, 1e-5);
    EXPECT_NEAR(out[0][0][i][1].item<float>(), w2 * 1.0, 1e-5);
    EXPECT_NEAR(map.raw[0][0][i][1].item<float>(), sc[1] - beta * (-1), 1e-5);
    EXPECT_NEAR(map.bias[0][0][i][1].item<float>(), -beta, 1e-6);
  }
}

nn::RiskTransformerOptions small_options(double beta) { return {5, 10, 16, 4, 2, 32, 0.0, beta}; }

TEST(RiskTransformer, PaddingContentDoesNotMatterAndWeightsAreDistributions) {
  torch::manual_seed(3);
  nn::RiskTransformer model(small_options(0.2));
  model->eval();
  torch::Tensor x = torch::randn({4, 10, 5});
  torch::Tensor valid = torch::ones({4, 10}, torch::kBool);
  valid.slice(1, 0, 6).fill_(false);  // only the last 4 steps exist
  std::vector<nn::AttentionMap> maps;
  torch::NoGradGuard no_grad;
  const torch::Tensor a = model->forward(x, valid, &maps);
  torch::Tensor x2 = x.clone();
  x2.slice(1, 0, 6).normal_();  // other garbage in the padding
  const torch::Tensor b = model->forward(x2, valid);
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6));
  // The fast path (last position only in the final block) equals the full computation.
  const torch::Tensor fast = model->forward(x, valid);
  EXPECT_TRUE(torch::allclose(a, fast, 1e-5, 1e-6));
  ASSERT_EQ(maps.size(), 2u);
  for (const auto& m : maps) {
    EXPECT_TRUE(torch::allclose(m.weights.sum(-1), torch::ones({4, 4, 10}), 1e-5, 1e-6));
    EXPECT_EQ(m.weights.slice(3, 0, 6).abs().max().item<float>(), 0.0f);
    EXPECT_TRUE(
        torch::allclose(m.biased.slice(3, 6, 10), m.raw.slice(3, 6, 10) + m.bias.slice(3, 6, 10)));
  }
}

RiskConfig small_risk() {
  RiskConfig c;
  c.d_model = 16;
  c.heads = 2;
  c.ffn = 32;
  c.buffer_size = 1000;
  c.min_per_buffer = 8;
  c.batch = 32;
  c.holdout = 0.0;
  return c;
}

TEST(HierarchicalReplay, BalancedBatchesHaveHalfOfEach) {
  const RiskConfig c = small_risk();
  HierarchicalReplay replay(c, 3);
  Rng rng(1, 0);
  std::vector<float> seq(10 * 3, 1.0f);
  for (int i = 0; i < 5; ++i) replay.add(seq.data(), 4, true, rng);
  for (int i = 0; i < 200; ++i) replay.add(seq.data(), 10, false, rng);
  EXPECT_EQ(replay.risk().size(), 5);
  EXPECT_EQ(replay.safe().size(), 200);
  const SequenceBatch b = replay.sample_balanced(64, rng);
  EXPECT_EQ(b.label.sum().item<float>(), 32.0f);
  EXPECT_EQ(b.x.size(0), 64);
  // Risk sequences were stored with 4 valid steps: the first 6 are masked.
  EXPECT_EQ(b.valid.slice(0, 0, 32).slice(1, 0, 6).any().item<bool>(), false);
  EXPECT_EQ(b.valid.slice(0, 0, 32).slice(1, 6, 10).all().item<bool>(), true);
}

TEST(TrajectoryLog, EveryWindowIsLabelledWhenTheOutcomeArrives) {
  RiskConfig c = small_risk();
  HierarchicalReplay replay(c, 3);
  TrajectoryLog log(10, 2);
  Rng rng(1, 0);
  const float s1[2] = {1, 2}, s2[2] = {3, 4}, s3[2] = {5, 6};
  log.append(7, s1, 0.1f);
  log.append(7, s2, 0.2f);
  log.append(7, s3, -0.3f);
  log.append(8, s1, 0.5f);
  std::vector<float> x(30);
  bool valid[10];
  log.window(7, x.data(), valid);
  for (int t = 0; t < 7; ++t) EXPECT_FALSE(valid[t]);
  EXPECT_TRUE(valid[9]);
  EXPECT_FLOAT_EQ(x[9 * 3 + 0], 5.0f);  // the current step is last
  EXPECT_FLOAT_EQ(x[9 * 3 + 2], -0.3f);
  EXPECT_FLOAT_EQ(x[7 * 3 + 2], 0.1f);
  EXPECT_FLOAT_EQ(x[0], 0.0f);  // padding is zero
  log.finish(7, /*collision=*/true, /*all_windows=*/true, false, replay, rng);
  log.finish(8, /*collision=*/false, true, false, replay, rng);
  EXPECT_EQ(replay.risk().size(), 3);  // windows ending at each of its 3 steps
  EXPECT_EQ(replay.safe().size(), 1);
  EXPECT_EQ(log.tracked(), 0u);
  // Only the last window, plus the braking copy labelled safe.
  log.append(9, s1, 0.9f);
  log.append(9, s2, 0.9f);
  log.finish(9, true, /*all_windows=*/false, /*braking_augmentation=*/true, replay, rng);
  EXPECT_EQ(replay.risk().size(), 4);
  EXPECT_EQ(replay.safe().size(), 2);
}

// Label = 1 exactly when the last action is positive; the rest of the history is noise.
// Returns the number of training batches until held-out balanced accuracy reaches 0.9.
int steps_to_learn_last_action(double beta, double* final_acc) {
  RiskConfig c = small_risk();
  c.beta = beta;
  c.lr = 3e-4;
  c.holdout = 0.2;
  c.batch = 64;
  RiskPredictor p(c, 4, 5);
  Rng rng(4, 0);
  std::vector<float> seq(10 * 5);
  for (int i = 0; i < 1500; ++i) {
    for (auto& v : seq) v = static_cast<float>(rng.uniform(-1, 1));
    const bool label = seq[9 * 5 + 4] > 0;
    p.replay().add(seq.data(), 10, label, p.rng());
  }
  int steps = 0;
  double acc = 0;
  while (steps < 1500) {
    for (int k = 0; k < 5; ++k, ++steps) p.train_step(p.replay().sample_balanced(c.batch, p.rng()));
    acc = p.holdout_accuracy();
    if (acc >= 0.9) break;
  }
  *final_acc = acc;
  return steps;
}

// Both attentions learn the pattern; the recency bias must not slow learning of a pattern at
// the most recent step (measured here: biased 60 batches, standard 55 to 0.9 held-out
// accuracy; the paper's speed-up does not show on a task this easy, docs/training.md).
TEST(RiskPredictor, LearnsALastActionPattern) {
  double acc_biased = 0, acc_standard = 0;
  const int biased = steps_to_learn_last_action(0.2, &acc_biased);
  const int standard = steps_to_learn_last_action(0.0, &acc_standard);
  EXPECT_GE(acc_biased, 0.9);
  EXPECT_GE(acc_standard, 0.9);
  EXPECT_LE(biased, 300);
  EXPECT_LE(standard, 300);
  EXPECT_LE(biased, 2 * standard) << "biased " << biased << ", standard " << standard;
}

TEST(RiskPredictor, CheckpointHoldsModelAndBuffers) {
  RiskConfig c = small_risk();
  RiskPredictor a(c, 4, 1);
  Rng rng(2, 0);
  std::vector<float> seq(10 * 5);
  for (int i = 0; i < 40; ++i) {
    for (auto& v : seq) v = static_cast<float>(rng.uniform(-1, 1));
    a.replay().add(seq.data(), 1 + i % 10, i % 3 == 0, rng);
  }
  a.train_round();
  const std::string path = ::testing::TempDir() + "risk.pt";
  {
    torch::serialize::OutputArchive out;
    a.save(out, true);
    out.save_to(path);
  }
  RiskPredictor b(c, 4, 99);
  torch::serialize::InputArchive in;
  in.load_from(path);
  b.load(in);
  EXPECT_EQ(b.replay().risk().size(), a.replay().risk().size());
  EXPECT_EQ(b.replay().safe().size(), a.replay().safe().size());
  BoolBuffer valid(10);
  for (std::size_t i = 0; i < valid.size(); ++i) valid[i] = true;
  const auto pa = a.predict(seq.data(), valid.data(), 1);
  const auto pb = b.predict(seq.data(), valid.data(), 1);
  EXPECT_FLOAT_EQ(pa[0], pb[0]);
  RiskConfig other = c;
  other.d_model = 32;
  RiskPredictor d(other, 4, 1);
  torch::serialize::InputArchive in2;
  in2.load_from(path);
  EXPECT_THROW(d.load(in2), std::exception);
}

}  // namespace
}  // namespace sacrwb::agents
