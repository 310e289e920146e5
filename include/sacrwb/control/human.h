// 'human': the behaviour of human drivers at an all-way-yield crossing, also the model of
// uncontrolled vehicles when the controller's penetration rate is below 1.
// Every vehicle stops at the line; it goes when (1) no conflicting vehicle is inside the box
// short of clearing the shared zone, (2) no conflicting vehicle stopped at its line has
// priority (stopped earlier; on a tie the one on the right, then straight before left, then a
// seeded coin, which also decides a tie whose priorities go round in a circle), (3) no moving,
// non-braking foe is due at the shared zone within the critical gap, and (4) it has stood at the
// line for its reaction time. Drivers are identical or each has its own critical gap and reaction
// time (HumanConfig::drivers).
#pragma once

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

// Constants of the human rule, shared with the safety layer's prediction of it
// (control/zone_guard.h).
namespace human_rule {
inline constexpr double kTie_s = 1e-6;           // stop times closer than this are simultaneous
inline constexpr double kMovingSpeed_mps = 1.0;  // slower foes are stopping or creeping to the line
// A foe nearer than this to its line is taken to be this far when asking whether it can still
// stop (sim/stopping.h), so the deceleration stays finite. With the default comfortable
// deceleration (5 m/s^2) a foe at its line then counts as unable to stop from 1 m/s up, the
// speed below which the rule takes a foe to be stopping anyway (kMovingSpeed_mps): at the line
// the two tests agree. 'signal' floors its own vehicles at 0.01 m (src/control/signal.cpp).
inline constexpr double kFoeMinToLine_m = 0.1;
}  // namespace human_rule

class HumanController final : public Controller {
 public:
  explicit HumanController(const HumanConfig& cfg = {});
  std::string name() const override { return "human"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;

  // How may_enter judges: whose traits, which vehicle to leave out, and what a tie that only
  // the seeded coin breaks means.
  struct Judgement {
    DriverTraits traits;
    sim::VehicleId ignore = sim::kNoVehicle;  // a foe to leave out (kNoVehicle: none)
    enum class CoinTie : std::uint8_t { kToss, kFoeFirst } coin_tie = CoinTie::kToss;
  };
  // The head vehicle at index `ego` may enter the box now, by its own traits.
  bool may_enter(const sim::TrafficView& view, int ego) const;
  bool may_enter(const sim::TrafficView& view, int ego, const Judgement& j) const;
  // Foe u (not yet crossed) will reach its side of zone z within the critical gap and shows
  // no sign of stopping.
  bool within_critical_gap(const sim::ObservedVehicle& u, const sim::ConflictZone& z,
                           double b_comfort_mps2, double critical_gap_s) const;
  // The foe at index `foe`, stopped at its line, goes before the one at `ego` (both stopped).
  static bool has_priority(const sim::TrafficView& view, int foe, int ego);
  // The same where the rule decides without the seeded coin: 1 = foe first, 0 = ego first,
  // -1 = only the coin decides.
  static int priority_without_coin(const sim::TrafficView& view, int foe, int ego);
  // Whose driver is at `index`, by the seeded draw of its traits.
  DriverTraits traits(const sim::TrafficView& view, int index) const {
    return cfg_.traits(view.tiebreak(index));
  }
  const HumanConfig& config() const { return cfg_; }

 private:
  HumanConfig cfg_;
};

}  // namespace sacrwb::control
