// 'idm': no intersection control at all (docs/baselines.md). Vehicles follow IDM and, inside
// the box, yield to foes occupying a conflict zone ahead, and nothing more; it shows what
// happens without coordination and proves that collision detection is live.
#pragma once

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

class IdmController final : public Controller {
 public:
  std::string name() const override { return "idm"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
};

}  // namespace sacrwb::control
