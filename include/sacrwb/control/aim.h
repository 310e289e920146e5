// 'aim': reservation-based intersection management after Dresner & Stone (2008), the strong
// FCFS baseline. The head vehicle of each lane asks, when it enters the control zone and then
// every aim.request_interval_s, for the time windows its planned trajectory (IDM from its current
// speed toward v_max, behind its leader as that leader moves now: TrafficView::leader) spends
// in each of its conflict zones, widened by a safety buffer. A request that overlaps no granted
// window of a conflicting movement, and that no human driver may cut into, is granted and the
// vehicle drives through on it; a rejected one holds toward the line and asks again. The
// reservation table is the safety layer's (control/zone_guard.h), which also keeps the
// vehicles clear of human drivers every sub-step.
#pragma once

#include "sacrwb/control/controller.h"
#include "sacrwb/control/zone_guard.h"

namespace sacrwb::control {

class AimController final : public Controller {
 public:
  using Window = ZoneGuard::Window;
  using Reservation = ZoneGuard::Reservation;

  // timed_slots: 'aim_slots', which grants a request that does not fit now the earliest
  // later slot it can reach at speed (ZoneGuard::request_slot) and moves it earlier when it can.
  explicit AimController(const AimConfig& cfg = {}, const GuardConfig& guard = {},
                         const HumanConfig& human = {}, bool timed_slots = false)
      : cfg_(cfg),
        guard_(
            {cfg.buffer_s + (timed_slots ? cfg.slot_buffer_s : 0.0), cfg.max_plan_s, timed_slots},
            guard, human),
        slots_(timed_slots) {}
  std::string name() const override { return slots_ ? "aim_slots" : "aim"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;
  ZoneGuard* guard() override { return &guard_; }
  const ZoneGuard& layer() const { return guard_; }
  // AimConfig::approach_blend from now on (the lookahead manager chooses it).
  void set_approach_blend(double w) { cfg_.approach_blend = w; }
  double approach_blend() const { return cfg_.approach_blend; }
  // A new episode: vehicle ids start again, so the table starts empty.
  void begin_episode() override { guard_.reset(); }
  std::vector<std::pair<std::string, double>> episode_metrics() const override;

  // The reservation table and planner (exposed for tests).
  std::vector<ZoneGuard::Window> plan(const sim::TrafficView& view, int index) const {
    return guard_.plan(view, index).windows;
  }
  bool fits(sim::MovementId m, const std::vector<ZoneGuard::Window>& windows) const {
    return guard_.fits(m, windows);
  }
  bool try_grant(sim::VehicleId id, sim::MovementId m, std::vector<ZoneGuard::Window> windows) {
    return guard_.try_grant(id, m, std::move(windows));
  }
  const std::map<sim::VehicleId, ZoneGuard::Reservation>& granted() const {
    return guard_.granted();
  }

 private:
  // AimConfig::approach_blend: the commands of the controlled vehicles without a grant.
  void blend_approach(const sim::TrafficView& view, sim::CommandSink& sink) const;

  AimConfig cfg_;
  ZoneGuard guard_;
  bool slots_;
};

}  // namespace sacrwb::control
