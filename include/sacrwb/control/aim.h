// 'aim': reservation-based intersection management after Dresner & Stone (2008), the strong
// FCFS baseline. The head vehicle of each lane asks, when it enters the control zone and then
// at every decision step, for the time windows its planned trajectory (IDM from its current
// speed toward v_max, behind its leader as that leader moves now: TrafficView::leader) spends
// in each of its conflict zones, widened by a safety buffer. A request that overlaps no granted
// window of a conflicting movement is granted and the vehicle drives through on it; a rejected
// one holds toward the line and asks again. Granted windows of one zone never overlap, and
// movements that merge into one exit lane are kept IDM's desired headway apart.
#pragma once

#include <array>
#include <unordered_map>
#include <vector>

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

class AimController final : public Controller {
 public:
  struct Window {
    sim::MovementId other;   // the zone shared with this movement
    double t_in_s, t_out_s;  // front enters / leaves its interval of the zone
  };
  struct Reservation {
    sim::VehicleId id;
    sim::MovementId movement;
    std::vector<Window> windows;
  };

  explicit AimController(const AimConfig& cfg = {}) : cfg_(cfg) {}
  std::string name() const override { return "aim"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;

  // The windows vehicle `index` would occupy if it drove on from now (exposed for tests).
  std::vector<Window> plan(const sim::TrafficView& view, int index) const;
  // True when the windows (widened by the buffer) overlap no granted window of a foe.
  bool fits(sim::MovementId m, const std::vector<Window>& windows) const;
  // Grants the request when it fits; the reservation table's only way in.
  bool try_grant(sim::VehicleId id, sim::MovementId m, std::vector<Window> windows);
  const std::unordered_map<sim::VehicleId, Reservation>& granted() const { return granted_; }

 private:
  std::vector<Window> simulate(const sim::TrafficView& view, int index, bool behind_leader) const;
  // Extra separation between movements that merge into one exit lane, s: the follower must
  // keep IDM's desired gap (s0 + v T) behind the leader after the merge, or it brakes inside
  // the box, behind its reserved windows. Set from the layout on the first command.
  std::array<std::array<double, sim::kNumMovements>, sim::kNumMovements> merge_headway_s_{};
  bool merge_headway_set_ = false;
  AimConfig cfg_;
  std::unordered_map<sim::VehicleId, Reservation> granted_;
};

}  // namespace sacrwb::control
