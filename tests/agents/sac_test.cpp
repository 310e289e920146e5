#include "sacrwb/agents/sac.h"

#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <cmath>

namespace sacrwb::agents {
namespace {

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

TEST(SquashedGaussian, LogProbIntegratesToOneAndMatchesTheCdf) {
  const double mean = 0.3, log_std = std::log(0.7);
  auto logp = [&](double a) {
    const double u = std::atanh(a);
    return nn::squashed_log_prob(torch::full({1}, u, torch::kFloat64),
                                 torch::full({1}, mean, torch::kFloat64),
                                 torch::full({1}, log_std, torch::kFloat64))
        .item<double>();
  };
  // Midpoint integration of the density over (-1, 1).
  const int n = 20000;
  double total = 0;
  for (int i = 0; i < n; ++i) total += std::exp(logp(-1.0 + (i + 0.5) * 2.0 / n)) * 2.0 / n;
  EXPECT_NEAR(total, 1.0, 2e-3);
  // Density against a finite difference of P(a < x) = Phi((atanh(x) - mean) / std).
  const double sd = std::exp(log_std);
  for (double a : {-0.9, -0.2, 0.0, 0.5, 0.95}) {
    const double h = 1e-5;
    const double p = (normal_cdf((std::atanh(a + h) - mean) / sd) -
                      normal_cdf((std::atanh(a - h) - mean) / sd)) /
                     (2 * h);
    EXPECT_NEAR(std::exp(logp(a)), p, 1e-4 * std::max(1.0, p)) << a;
  }
}

TEST(SoftTarget, HandValues) {
  auto t = [](double v) { return torch::full({1, 1}, v); };
  // y = r + gamma (1 - d) (min(q1, q2) - alpha logp) = 1 + 0.9 (2 + 0.1)
  EXPECT_NEAR(soft_target(t(1), t(0), t(2), t(3), t(-0.5), 0.2, 0.9).item<double>(), 2.89, 1e-6);
  // Terminated: no bootstrap.
  EXPECT_NEAR(soft_target(t(1), t(1), t(2), t(3), t(-0.5), 0.2, 0.9).item<double>(), 1.0, 1e-6);
}

SacConfig small_config() {
  SacConfig c;
  c.hidden = 32;
  c.batch = 64;
  c.replay_capacity = 10000;
  c.critic_lr = 1e-3;
  c.actor_lr = 1e-3;
  return c;
}

// s0 -> s1 -> end, reward 1 per step, whatever the action: with no entropy bonus the critic
// must converge to Q(s1) = 1 and Q(s0) = 1 + gamma.
TEST(Sac, CriticLearnsTheTwoStateToyMdp) {
  SacConfig c = small_config();
  c.auto_alpha = false;
  c.initial_alpha = 1e-8;
  Sac sac(2, c, 3);
  Rng rng(1, 0);
  const float s0[2] = {1, 0}, s1[2] = {0, 1};
  for (int i = 0; i < 512; ++i) {
    const float a = static_cast<float>(rng.uniform(-1, 1));
    sac.replay().add(s0, a, 1.0f, s1, false);
    sac.replay().add(s1, a, 1.0f, nullptr, true);
  }
  for (int i = 0; i < 1500; ++i) sac.update_from_replay();
  torch::NoGradGuard no_grad;
  for (double a : {-0.8, 0.0, 0.6}) {
    const auto act = torch::full({1, 1}, a);
    auto [q1a, q2a] = sac.critic()->forward(torch::tensor({{1.0f, 0.0f}}), act);
    auto [q1b, q2b] = sac.critic()->forward(torch::tensor({{0.0f, 1.0f}}), act);
    EXPECT_NEAR(q1a.item<double>(), 1.0 + c.gamma, 0.05);
    EXPECT_NEAR(q2a.item<double>(), 1.0 + c.gamma, 0.05);
    EXPECT_NEAR(q1b.item<double>(), 1.0, 0.05);
  }
}

// A continuous contextual bandit: observe x in [-1, 1], earn -(a - x)^2.
TEST(Sac, LearnsASmallContinuousTask) {
  SacConfig c = small_config();
  c.hidden = 64;
  Sac sac(1, c, 5);
  Rng rng(2, 0);
  for (int step = 0; step < 2500; ++step) {
    const float x = static_cast<float>(rng.uniform(-1, 1));
    const float a = step < 200 ? static_cast<float>(rng.uniform(-1, 1)) : sac.act(&x, 1, false)[0];
    sac.replay().add(&x, a, -(a - x) * (a - x), nullptr, true);
    if (step >= 200) sac.update_from_replay();
  }
  double err = 0;
  for (int i = 0; i < 200; ++i) {
    const float x = -1.0f + 2.0f * (i + 0.5f) / 200;
    const float a = sac.act(&x, 1, true)[0];
    err += (a - x) * (a - x) / 200;
  }
  EXPECT_LT(err, 0.02);
}

// The temperature follows the entropy: with the policy's entropy above the target alpha falls,
// below it alpha rises (the loss -alpha (log pi + target) pushes log alpha by their gap).
double alpha_after_updates(double target_entropy, double* entropy) {
  SacConfig c = small_config();
  c.initial_alpha = 0.1;
  c.alpha_lr = 1e-2;
  c.target_entropy = target_entropy;
  Sac sac(2, c, 7);
  Rng rng(3, 0);
  for (int i = 0; i < 512; ++i) {
    const float o[2] = {static_cast<float>(rng.uniform(-1, 1)), 0.5f};
    sac.replay().add(o, static_cast<float>(rng.uniform(-1, 1)), 0.0f, o, false);
  }
  SacLosses l;
  for (int i = 0; i < 100; ++i) l = sac.update_from_replay();
  *entropy = l.entropy;
  return sac.alpha();
}

TEST(Sac, TemperatureMovesAlphaTowardTheTargetEntropy) {
  double entropy_low = 0, entropy_high = 0;
  // A tanh-squashed Gaussian on [-1, 1] has entropy at most log 2 = 0.69: -5 is far below
  // the policy's, +5 out of reach.
  const double alpha_low = alpha_after_updates(-5.0, &entropy_low);
  const double alpha_high = alpha_after_updates(5.0, &entropy_high);
  EXPECT_GT(entropy_low, -5.0);
  EXPECT_LT(entropy_high, 5.0);
  EXPECT_LT(alpha_low, 0.1 * 0.5);   // 100 steps of lr 1e-2 on log alpha: about e^-1
  EXPECT_GT(alpha_high, 0.1 * 2.0);  // and about e^+1
}

TEST(Sac, BatchedActionsMatchSingleOnes) {
  Sac sac(3, small_config(), 1);
  const std::vector<float> obs = {0.1f, 0.2f, 0.3f, -1.0f, 0.5f, 0.0f, 0.9f, 0.9f, -0.4f};
  const auto batched = sac.act(obs.data(), 3, true);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(sac.act(obs.data() + 3 * i, 1, true)[0], batched[i]);
}

TEST(Sac, ActWithNoiseIsTheSquashedSampleOfThatNoise) {
  Sac sac(3, small_config(), 1);
  const std::vector<float> obs = {0.1f, 0.2f, 0.3f, 0.1f, 0.2f, 0.3f, 0.9f, 0.9f, -0.4f};
  const std::vector<float> zero(3, 0.0f), noise = {1.0f, -1.0f, 0.5f};
  const auto mean = sac.act(obs.data(), 3, true);
  const auto at_zero = sac.act_with_noise(obs.data(), 3, zero.data());
  const auto noisy = sac.act_with_noise(obs.data(), 3, noise.data());
  torch::NoGradGuard no_grad;
  const auto [mu, log_std] = sac.actor()->forward(
      torch::from_blob(const_cast<float*>(obs.data()), {3, 3}, torch::kFloat32));
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(at_zero[i], mean[i]);
    EXPECT_FLOAT_EQ(noisy[i], std::tanh(mu[i][0].item<float>() +
                                        noise[i] * std::exp(log_std[i][0].item<float>())));
  }
  EXPECT_GT(noisy[0], mean[0]);  // the same observation, noise +1 and -1
  EXPECT_LT(noisy[1], mean[1]);
}

TEST(Sac, CheckpointRoundTrip) {
  SacConfig c = small_config();
  Sac a(4, c, 11);
  Rng rng(3, 0);
  std::vector<float> o(4);
  for (int i = 0; i < 300; ++i) {
    for (auto& x : o) x = static_cast<float>(rng.uniform(-1, 1));
    a.replay().add(o.data(), static_cast<float>(rng.uniform(-1, 1)), o[0], o.data(), i % 7 == 0);
  }
  for (int i = 0; i < 20; ++i) a.update_from_replay();
  const std::string path = ::testing::TempDir() + "sac.pt";
  {
    torch::serialize::OutputArchive out;
    a.save(out, true);
    out.save_to(path);
  }
  Sac b(4, c, 999);  // different seed: everything must come from the checkpoint
  torch::serialize::InputArchive in;
  in.load_from(path);
  b.load(in);
  EXPECT_EQ(b.replay().size(), 300);
  EXPECT_EQ(b.updates(), 20);
  EXPECT_DOUBLE_EQ(a.alpha(), b.alpha());
  for (int i = 0; i < 5; ++i) {
    for (auto& x : o) x = static_cast<float>(rng.uniform(-1, 1));
    EXPECT_EQ(a.act(o.data(), 1, true), b.act(o.data(), 1, true));
    EXPECT_EQ(a.act(o.data(), 1, false), b.act(o.data(), 1, false));  // same noise stream
  }
  // Training continues identically.
  const SacLosses la = a.update_from_replay(), lb = b.update_from_replay();
  EXPECT_DOUBLE_EQ(la.critic, lb.critic);
  EXPECT_DOUBLE_EQ(la.actor, lb.actor);
  // A mismatched network is refused.
  SacConfig other = c;
  other.hidden = 16;
  Sac d(4, other, 1);
  torch::serialize::InputArchive in2;
  in2.load_from(path);
  EXPECT_THROW(d.load(in2), std::exception);
}

}  // namespace
}  // namespace sacrwb::agents

#include "sacrwb/agents/dqn.h"

namespace sacrwb::agents {
namespace {

// A discrete contextual bandit: observe x in [-1, 1]; action 1 pays 1 when x > 0, action 0
// pays 1 when x <= 0.
TEST(Dqn, LearnsASmallDiscreteTask) {
  DqnConfig c;
  c.hidden = 32;
  c.batch = 64;
  c.replay_capacity = 10000;
  c.lr = 1e-3;
  c.warmup_steps = 200;
  c.epsilon_decay_steps = 1000;
  c.target_every = 50;
  Dqn dqn(1, 2, c, 4);
  Rng rng(6, 0);
  for (int step = 0; step < 2000; ++step) {
    const float x = static_cast<float>(rng.uniform(-1, 1));
    const int a = dqn.act(&x, 1, dqn.epsilon_at(step))[0];
    const float r = (a == 1) == (x > 0) ? 1.0f : 0.0f;
    dqn.replay().add(&x, static_cast<float>(a), r, nullptr, true);
    if (step >= c.warmup_steps) dqn.update_from_replay();
  }
  int correct = 0;
  for (int i = 0; i < 200; ++i) {
    const float x = -1.0f + 2.0f * (i + 0.5f) / 200;
    correct += (dqn.act(&x, 1, 0.0)[0] == 1) == (x > 0) ? 1 : 0;
  }
  EXPECT_GE(correct, 190);
  EXPECT_NEAR(dqn.epsilon_at(0), 1.0, 1e-12);
  EXPECT_NEAR(dqn.epsilon_at(100000), c.epsilon_end, 1e-12);
}

}  // namespace
}  // namespace sacrwb::agents
