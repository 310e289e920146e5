// 'fcfs': the paper's first-come-first-served baseline (section IV-C; docs/baselines.md).
// Every vehicle holds at the line; its timestamp is the moment it reaches the line at the head
// of its lane; it enters only when every conflicting vehicle with an earlier timestamp has
// cleared the shared conflict zone. Ties break on a seeded random draw made at insertion.
// Non-conflicting movements go together. This is the weak FCFS; 'aim' is the strong one.
#pragma once

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

class FcfsController final : public Controller {
 public:
  std::string name() const override { return "fcfs"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
  bool may_enter(const sim::TrafficView& view, int ego) const;
};

}  // namespace sacrwb::control
