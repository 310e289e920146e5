// 'human': the behaviour of human drivers at an all-way-yield crossing, also the model of
// uncontrolled vehicles when the controller's penetration rate is below 1.
// Every vehicle stops at the line; it goes when (1) no conflicting vehicle is inside the box
// short of clearing the shared zone, (2) no conflicting vehicle stopped at its line has
// priority (stopped earlier; on a tie the one on the right, then straight before left, then a
// seeded coin), and (3) no moving, non-braking foe is due at the shared zone within the
// critical gap.
#pragma once

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

class HumanController final : public Controller {
 public:
  explicit HumanController(const HumanConfig& cfg = {}) : cfg_(cfg) {}
  std::string name() const override { return "human"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;

  // The head vehicle at index `ego` may enter the box now.
  bool may_enter(const sim::TrafficView& view, int ego) const;
  // Foe u (not yet crossed) will reach its side of zone z within the critical gap and shows
  // no sign of stopping.
  bool within_critical_gap(const sim::ObservedVehicle& u, const sim::ConflictZone& z,
                           double b_comfort_mps2) const;
  // The foe at index `foe`, stopped at its line, goes before the one at `ego` (both stopped).
  static bool has_priority(const sim::TrafficView& view, int foe, int ego);

 private:
  HumanConfig cfg_;
};

}  // namespace sacrwb::control
