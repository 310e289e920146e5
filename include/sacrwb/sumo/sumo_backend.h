// The SUMO backend (docs/sumo.md): the same scenario as sim::World, simulated by SUMO
// through libsumo. Arrivals come from the same demand generator and seed, enter under the
// built-in insertion rule, and drive SUMO's IDM with the scenario's parameters. Every sub-step
// SUMO's state is mirrored into sim::Vehicle in built-in route coordinates (the path through
// the box scaled to the built-in length), so controllers, the observation and the metrics run
// on the same code path as in the built-in simulator. Controlled vehicles in the zone follow
// their commands with SUMO's junction right of way off; SUMO keeps their lane safety.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "sacrwb/core/rng.h"
#include "sacrwb/sim/backend.h"
#include "sacrwb/sim/demand.h"
#include "sacrwb/sim/idm.h"
#include "sacrwb/sim/world.h"
#include "sacrwb/sumo/network.h"
#include "sacrwb/sumo/session.h"

namespace sacrwb::sumo {

// Pieces of the mirror every SUMO backend shares (the single intersection and the grid).
//
// The route position of a vehicle on one of its movement's internal lanes: SUMO's path
// through the box scaled to the built-in length; `fallback_m` when the lane is not on it.
double box_position_m(const sim::Route& r, const std::vector<InternalLane>& lanes,
                      const std::string& lane, double lane_pos_m, double fallback_m);
// Moves v's record to `link` at route position pos_m with SUMO's speed: acceleration, its
// integral, standstills, waiting before the line.
void mirror_motion(sim::Vehicle& v, const sim::Route& r, int link, double pos_m, double speed_mps,
                   double dt_s);
// True when `u` drives ahead of `ego` on the same lanes: the same movement, the same approach
// lane before the line, a movement sharing the ego's lane (shared layout), or the ego's exit.
bool on_own_path(const sim::Layout& layout, const sim::Vehicle& ego, const sim::Vehicle& u);
// Hands SUMO vehicle `name` the command of its record v for the next step: in the control zone
// a speed (SUMO's safe speed behind the leader still applies), elsewhere SUMO's own IDM.
void apply_command(Session& session, const std::string& name, const sim::Vehicle& v,
                   const sim::ScenarioConfig& cfg, const sim::IdmModel& idm, double dt_s);
// A new record of a vehicle entering on movement m's approach, its front at route position
// pos_m.
sim::Vehicle entering_vehicle(const sim::Layout& layout, sim::MovementId m, sim::VehicleId id,
                              double pos_m, double speed_mps);
// The speed mode a vehicle is added with (session.h).
int speed_mode(const sim::ScenarioConfig& cfg, bool sumo_drives);

struct SumoBackendOptions {
  // Junction type of the generated network; controllers drive the vehicles unless
  // `sumo_drives` (the `sumo:TYPE` baselines: SUMO's own junction control, no commands).
  std::string junction_type = "priority";
  bool sumo_drives = false;
};

class SumoBackend final : public sim::Backend {
 public:
  SumoBackend(const sim::ScenarioConfig& cfg, std::uint64_t seed,
              const SumoBackendOptions& options = {});
  ~SumoBackend() override;

  // TrafficView
  const sim::Layout& layout() const override { return layout_; }
  const sim::ScenarioConfig& config() const override { return cfg_; }
  double time_s() const override { return time_s_; }
  const std::vector<sim::Vehicle>& vehicle_records() const override { return vehicles_; }
  int index_of(sim::VehicleId id) const override;
  sim::IndexRange box_occupants(sim::MovementId m) const override {
    return sim::IndexRange::of(occupants_[m]);
  }
  int lane_head(int approach_link) const override;

  // Backend
  void substep(sim::CommandSource& source) override;
  sim::CommandSink command_sink() override { return sim::CommandSink(vehicles_); }
  const sim::StepEvents& events() const override { return events_; }
  void clear_events() override { events_.clear(); }
  void begin_decision_interval() override;
  sim::Metrics metrics() const override;
  std::int64_t steps() const override { return substeps_; }

  // A vehicle placed by hand on its approach (spec.d_m < 0; tests, scripted scenarios). SUMO
  // inserts it in the next sub-step.
  sim::VehicleId spawn(const sim::SpawnSpec& spec);

 private:
  struct Pending {
    double scheduled_s;
    sim::MovementId movement;
  };
  void insert();
  sim::VehicleId add_vehicle(sim::MovementId m, double pos_m, double speed_mps, double scheduled_s);
  void apply_commands();
  void read_state();

  sim::ScenarioConfig cfg_;
  sim::Layout layout_;
  SumoBackendOptions options_;
  sim::DemandProfile profile_;
  sim::DemandGenerator demand_;
  sim::IdmModel idm_;
  TempDir dir_;  // network and routes; removed with the backend
  InternalLanes internal_;
  std::unique_ptr<Session> session_;

  double time_s_ = 0, dt_ = 0.1;
  std::int64_t substeps_ = 0;
  sim::VehicleId next_id_ = 0;
  std::vector<sim::Vehicle> vehicles_;
  std::unordered_map<sim::VehicleId, int> index_;
  Rng rng_;                                   // tie-break draws, as sim::World
  std::vector<std::deque<Pending>> backlog_;  // per approach link
  std::vector<std::vector<int>> occupants_;
  sim::StepEvents events_;
  sim::MetricsRecorder metrics_;
  std::vector<sim::DemandGenerator::Arrival> arrivals_;
};

}  // namespace sacrwb::sumo
