// Risk predictor and hierarchical replay settings (docs/training.md; paper
// sections III-C, III-D), torch-free.
#pragma once

#include <cstdint>
#include <string>

#include "sacrwb/core/config.h"

namespace sacrwb::agents {

// Which windows of a finished trajectory the hierarchical replay stores: every one, or only
// the last (the reference code).
enum class RiskWindows : std::uint8_t { kAll, kLast };
inline constexpr config::EnumNames<RiskWindows, 2> kRiskWindows{
    {{RiskWindows::kAll, "all"}, {RiskWindows::kLast, "last"}}};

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

  void visit(config::Visitor& v);
};

}  // namespace sacrwb::agents
