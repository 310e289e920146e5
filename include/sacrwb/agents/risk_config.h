// Risk predictor and hierarchical replay settings (docs/training.md; paper
// sections III-C, III-D), torch-free.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sacrwb/core/config.h"

namespace sacrwb::agents {

// Which windows of a finished trajectory the hierarchical replay stores: every one, or only
// the last (the reference code).
enum class RiskWindows : std::uint8_t { kAll, kLast };
inline constexpr config::EnumNames<RiskWindows, 2> kRiskWindows{
    {{RiskWindows::kAll, "all"}, {RiskWindows::kLast, "last"}}};

// Where the predictor's labels come from: what the policy did and led to (the paper), or
// branches of the simulation that try each candidate action at sampled decision points
// (docs/training.md, "Counterfactual labels"; built-in simulator only).
enum class RiskLabels : std::uint8_t { kObserved, kCounterfactual };
inline constexpr config::EnumNames<RiskLabels, 2> kRiskLabels{
    {{RiskLabels::kObserved, "observed"}, {RiskLabels::kCounterfactual, "counterfactual"}}};

// What each step of the predictor's history holds besides the action: the policy's
// observation (the paper) or that plus the nearest vehicle of each conflicting movement
// (the manager features of include/sacrwb/env/observation.h).
enum class RiskInput : std::uint8_t { kPaper, kExtended };
inline constexpr config::EnumNames<RiskInput, 2> kRiskInputs{
    {{RiskInput::kPaper, "paper"}, {RiskInput::kExtended, "extended"}}};

// Where the risk reward r_risk = -P comes from: the predictor's P (the paper) or the share of
// collisions among branches of the simulator from the present with the taken action and
// resampled futures (docs/training.md, "A simulated risk signal"). Simulated is privileged by
// design: it reads the whole true world, which no vehicle could; the built-in simulator only.
enum class RiskSignal : std::uint8_t { kPredictor, kSimulated };
inline constexpr config::EnumNames<RiskSignal, 2> kRiskSignals{
    {{RiskSignal::kPredictor, "predictor"}, {RiskSignal::kSimulated, "simulated"}}};

struct RiskConfig {
  std::int64_t history = 10;  // N: the agent's most recent (state, action) pairs
  std::int64_t d_model = 128, heads = 4, layers = 2, ffn = 512;
  double dropout = 0.1;
  double beta = 0.2;  // recency bias per step; the no-bias variant uses 0
  double lr = 1e-5;   // AdamW (paper)
  double weight_decay = 0.01;
  double grad_clip = 1.0;
  std::int64_t batch = 128;          // paper
  std::int64_t buffer_size = 10000;  // per label (risk / safe)
  std::int64_t min_per_buffer = 64;  // training starts once both hold this many
  std::int64_t train_every = 50;     // env steps
  std::int64_t batches = 4;          // balanced batches per training round
  RiskWindows windows = RiskWindows::kAll;
  bool braking_augmentation = false;  // reference code: risk copy with full braking, labelled safe
  double holdout = 0.1;               // share of sequences kept aside to measure accuracy
  RiskLabels labels = RiskLabels::kObserved;
  RiskInput input = RiskInput::kPaper;
  // Counterfactual labels: a decision point is branched with probability 1 / branch_every per
  // decision step; its ego is drawn with weight conflict_weight when a conflicting foe is
  // active (else 1); each of `candidates` actions evenly spaced over [-1, 1] is held for one
  // decision, then the policy drives for at most branch_horizon decisions.
  std::int64_t candidates = 5;
  double branch_every = 4.0;
  double conflict_weight = 4.0;
  std::int64_t branch_horizon = 20;
  // The risk reward's source; with `simulated`, every agent's decision is branched over
  // signal_futures resampled futures (each at most branch_horizon decisions).
  RiskSignal signal = RiskSignal::kPredictor;
  std::int64_t signal_futures = 2;

  // The candidate actions in [-1, 1], lowest first.
  std::vector<float> candidate_actions() const;

  void visit(config::Visitor& v);
};

}  // namespace sacrwb::agents
