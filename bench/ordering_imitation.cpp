// The learned ordering policy by imitation (docs/ordering.md, "A learned ordering policy"):
// labels from the lookahead manager's rollouts on TRAIN_WORLDS worlds (seeds 1..), behaviour
// cloning, ROUNDS rounds of DAgger (the policy drives worlds 101.., 201.., ... and the rollouts
// label its states; it is fitted again on every label so far), then EVAL_WORLDS episodes
// (seeds 1001..) of STEPS decision steps each under aim_slots, lookahead and the policy on the
// same worlds: delay (the tables' delay_s, a mean over episodes), crossed, collisions involving a
// controlled vehicle, and the time per intersection-decision (command() in the sub-steps where
// the manager decided, its base rule's work included). One core.
//   build/bench/ordering_imitation LAYOUT DEMAND [RV_RATE] [TRAIN_WORLDS] [STEPS] [ROUNDS]
//                                  [EVAL_WORLDS] [EPOCHS]
// With --run RUN_DIR instead, a trained run of algorithm ordering-policy: per round, its labels,
// the share of them where today's order and where the run's final network pick among the
// rollouts' best, and what each costs against the best (the fit on its own training labels:
// whether the network can represent what it is taught).
//   build/bench/ordering_imitation --run RUN_DIR
// With --refit, the run's labels fitted afresh by a network of the given size (the last world of
// every round held out): what the capacity and the epochs buy, without labelling again.
// With TRAIN_WORLDS, only the first that many worlds' labels are fitted (the data's worth).
//   build/bench/ordering_imitation --refit RUN_DIR EPOCHS D_MODEL LAYERS [TEMPERATURE_VS]
//                                  [TRAIN_WORLDS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "ordering_policy.h"
#include "ordering_trainer.h"
#include "sacrwb/control/aim.h"
#include "sacrwb/control/runner.h"
#include "sacrwb/core/config.h"
#include "sacrwb/core/training_log.h"
#include "sacrwb/experiment/policy.h"
#include "sacrwb/experiment/train_config.h"
#include "sacrwb/sim/world.h"

namespace {

using namespace sacrwb;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

struct Totals {
  std::int64_t episodes = 0, crossed = 0, collisions = 0;
  double delay_s = 0;
  std::vector<double> decision_ms;
};

// One episode of `ctl` on world `seed`, timing the sub-steps in which `decided` grew.
template <typename Decided>
void episode(control::Controller& ctl, const sim::ScenarioConfig& cfg,
             const control::ControlConfig& cc, std::uint64_t seed, int steps, Decided decided,
             Totals& t) {
  ctl.begin_episode();
  sim::World world(cfg, seed);
  control::MixedTraffic source(ctl, cc.human);
  const int substeps = world.config().world.substeps_per_decision();
  for (int step = 0; step < steps; ++step) {
    world.begin_decision_interval();
    for (int k = 0; k < substeps; ++k) {
      source.set_decision_due(k == 0);
      const std::int64_t before = decided();
      const auto start = std::chrono::steady_clock::now();
      world.substep(source);
      if (decided() > before) t.decision_ms.push_back(1000.0 * seconds_since(start));
    }
    world.clear_events();
  }
  const sim::Metrics m = world.metrics();
  ++t.episodes;
  t.crossed += m.crossed;
  t.collisions += m.collisions_controlled;
  t.delay_s += m.delay_s;
}

void report(const char* name, const Totals& t) {
  std::printf("| %s | %.2f | %lld | %lld | %.3f | %.3f |\n", name,
              t.episodes > 0 ? t.delay_s / static_cast<double>(t.episodes) : 0.0,
              static_cast<long long>(t.crossed), static_cast<long long>(t.collisions),
              quantile(t.decision_ms, 0.5), quantile(t.decision_ms, 0.99));
}

// The --run report.
int report_run(const std::string& run_dir) {
  experiment::OrderingRunState state = experiment::read_ordering_run(run_dir);
  const TrainingLog log = read_training_log(run_dir + "/metrics.csv");
  const experiment::TrainConfig cfg = experiment::load_train_config(run_dir + "/config.toml", {});
  const std::int64_t per_round = cfg.ordering_policy.worlds_per_round;
  std::printf(
      "| round | labels | today's among the best | its cost (veh-s) | the network's | its cost "
      "|\n|---|---|---|---|---|---|\n");
  std::size_t at = 0;
  for (std::size_t e = 0; e < log.episodes.size(); e += static_cast<std::size_t>(per_round)) {
    std::vector<experiment::OrderingLabel> round;
    for (std::size_t k = e; k < std::min(log.episodes.size(), e + per_round); ++k)
      for (std::int64_t n = 0; n < log.episodes[k].transitions && at < state.labels.size(); ++n)
        round.push_back(std::move(state.labels[at++]));
    std::vector<experiment::OrderingLabel> judged;
    double today_cost = 0, today_best = 0;
    for (experiment::OrderingLabel& l : round) {
      if (l.scores.size() < 2) continue;
      const double least = *std::min_element(l.scores.begin(), l.scores.end());
      today_cost += l.scores[0] - least;
      today_best += l.scores[0] <= least + 1e-9 ? 1 : 0;
      judged.push_back(std::move(l));
    }
    const double n = std::max<double>(1.0, static_cast<double>(judged.size()));
    std::printf("| %zu | %zu | %.3f | %.3f | %.3f | %.3f |\n",
                e / static_cast<std::size_t>(per_round), judged.size(), today_best / n,
                today_cost / n, state.policy.agreement(judged), state.policy.regret_vs(judged));
  }
  return 0;
}

// The share of `labels` (two or more candidates) where `policy` picks among the best, and its
// cost against the best, as "0.000 / 0.000".
std::string judged(experiment::OrderingPolicy& policy,
                   const std::vector<experiment::OrderingLabel>& labels) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3f / %.3f", policy.agreement(labels),
                policy.regret_vs(labels));
  return text;
}

// The same for always keeping today's order (the first candidate).
std::string today(const std::vector<experiment::OrderingLabel>& labels) {
  double best = 0, cost = 0, n = 0;
  for (const experiment::OrderingLabel& l : labels) {
    if (l.scores.size() < 2) continue;
    const double least = *std::min_element(l.scores.begin(), l.scores.end());
    best += l.scores[0] <= least + 1e-9 ? 1 : 0;
    cost += l.scores[0] - least;
    ++n;
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.3f / %.3f", best / std::max(1.0, n), cost / std::max(1.0, n));
  return text;
}

int refit_run(const std::string& run_dir, int epochs, int d_model, int layers, double temperature,
              std::size_t train_worlds) {
  experiment::OrderingRunState state = experiment::read_ordering_run(run_dir);
  const TrainingLog log = read_training_log(run_dir + "/metrics.csv");
  const experiment::TrainConfig cfg = experiment::load_train_config(run_dir + "/config.toml", {});
  const auto per_round = static_cast<std::size_t>(cfg.ordering_policy.worlds_per_round);
  std::vector<experiment::OrderingLabel> train, held_out;
  std::size_t at = 0;
  for (std::size_t e = 0; e < log.episodes.size(); ++e)
    for (std::int64_t n = 0; n < log.episodes[e].transitions && at < state.labels.size(); ++n)
      if ((e + 1) % per_round == 0)
        held_out.push_back(std::move(state.labels[at++]));
      else if (e < train_worlds)
        train.push_back(std::move(state.labels[at++]));
      else
        ++at;
  experiment::OrderingPolicyShape shape;
  shape.d_model = d_model;
  shape.layers = layers;
  shape.ffn = 2 * d_model;
  experiment::OrderingPolicy policy(1, shape);
  experiment::ImitationOptions opt;
  opt.epochs = epochs;
  opt.temperature_vs = temperature;
  const auto start = std::chrono::steady_clock::now();
  policy.imitate(train, opt);
  std::printf(
      "%zu labels fitted, %zu held out; width %d, %d blocks, %d epochs, T %.2f (%.0f s)\n"
      "among the best / cost (veh-s): fitted %s, held out %s; today's order on the held out "
      "%s\n",
      train.size(), held_out.size(), d_model, layers, epochs, temperature, seconds_since(start),
      judged(policy, train).c_str(), judged(policy, held_out).c_str(), today(held_out).c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "--run") {
      experiment::set_torch_threads(1);
      return report_run(argv[2]);
    }
    if (argc >= 6 && std::string(argv[1]) == "--refit") {
      experiment::set_torch_threads(1);
      return refit_run(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]),
                       argc > 6 ? std::atof(argv[6]) : 0.0,
                       argc > 7 ? static_cast<std::size_t>(std::atoi(argv[7])) : SIZE_MAX);
    }
    if (argc < 3) {
      std::fprintf(stderr,
                   "usage: ordering_imitation LAYOUT DEMAND [RV_RATE] [TRAIN_WORLDS] [STEPS] "
                   "[ROUNDS] [EVAL_WORLDS] [EPOCHS]\n");
      return 2;
    }
    sim::ScenarioConfig cfg;
    cfg.layout.layout = config::parse_enum("layout", argv[1], sim::kLaneLayouts);
    cfg.demand.profile = argv[2];
    cfg.world.rv_rate = argc > 3 ? std::atof(argv[3]) : 1.0;
    const int worlds = argc > 4 ? std::atoi(argv[4]) : 4;
    const int steps = argc > 5 ? std::atoi(argv[5]) : 1000;
    const int rounds = argc > 6 ? std::atoi(argv[6]) : 2;
    const int eval_worlds = argc > 7 ? std::atoi(argv[7]) : 3;
    experiment::ImitationOptions opt;
    opt.epochs = argc > 8 ? std::atoi(argv[8]) : 20;
    experiment::set_torch_threads(1);
    const control::ControlConfig cc;

    auto start = std::chrono::steady_clock::now();
    std::vector<experiment::OrderingLabel> labels;
    auto add = [&labels](std::vector<experiment::OrderingLabel> more) {
      labels.insert(labels.end(), std::make_move_iterator(more.begin()),
                    std::make_move_iterator(more.end()));
    };
    for (int w = 1; w <= worlds; ++w) add(experiment::collect_ordering_labels(cfg, cc, w, steps));
    std::printf("behaviour cloning: %zu labels from %d worlds (%.0f s)\n", labels.size(), worlds,
                seconds_since(start));
    auto policy = std::make_shared<experiment::OrderingPolicy>(1);
    start = std::chrono::steady_clock::now();
    policy->imitate(labels, opt);
    std::printf("  fitted (%.0f s): agreement on its labels %.3f\n", seconds_since(start),
                policy->agreement(labels));
    for (int r = 1; r <= rounds; ++r) {
      start = std::chrono::steady_clock::now();
      std::vector<experiment::OrderingLabel> fresh;
      for (int w = 1; w <= worlds; ++w) {
        std::vector<experiment::OrderingLabel> more =
            experiment::collect_ordering_labels(cfg, cc, 100 * r + w, steps, policy.get());
        fresh.insert(fresh.end(), std::make_move_iterator(more.begin()),
                     std::make_move_iterator(more.end()));
      }
      const double on_own = policy->agreement(fresh), regret = policy->regret_vs(fresh);
      add(std::move(fresh));
      policy->imitate(labels, opt);
      std::printf(
          "DAgger round %d: on its own states agreement %.3f, regret %.2f veh-s; %zu "
          "labels in all (%.0f s)\n",
          r, on_own, regret, labels.size(), seconds_since(start));
    }

    std::printf(
        "\n| controller | delay (s) | crossed | collisions, controlled | median ms | "
        "p99 ms |\n|---|---|---|---|---|---|\n");
    Totals slots_t, lookahead_t, policy_t;
    for (int w = 0; w < eval_worlds; ++w) {
      const std::uint64_t seed = 1001 + static_cast<std::uint64_t>(w);
      control::AimController slots(cc.aim, cc.guard, cc.human, true);
      const std::int64_t none = 0;
      episode(
          slots, cfg, cc, seed, steps, [&none] { return none; }, slots_t);
      control::LookaheadController lookahead(cc);
      episode(
          lookahead, cfg, cc, seed, steps, [&lookahead] { return lookahead.decisions(); },
          lookahead_t);
      experiment::OrderingPolicyController learned(policy, cc);
      const auto* decisions = &learned;
      episode(
          learned, cfg, cc, seed, steps, [decisions] { return decisions->decisions(); }, policy_t);
    }
    report("aim_slots", slots_t);
    report("lookahead", lookahead_t);
    report("ordering_policy", policy_t);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ordering_imitation: %s\n", e.what());
    return 1;
  }
}
