// The one contract every simulation backend implements (the built-in World, later SUMO), and
// the read-only view of traffic that controllers and the environment are given. A controller
// sees only this view: positions, speeds and timestamps a roadside unit could know.
#pragma once

#include <cstdint>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"
#include "sacrwb/sim/metrics.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

class TrafficView {
 public:
  virtual ~TrafficView() = default;
  virtual const Layout& layout() const = 0;
  virtual const ScenarioConfig& config() const = 0;
  virtual double time_s() const = 0;
  virtual const std::vector<Vehicle>& vehicles() const = 0;
  // Index into vehicles() of a live vehicle, or -1.
  virtual int index_of(VehicleId id) const = 0;
  // Indices of the vehicles of movement m whose front is in [0, box length + vehicle length):
  // everything that may occupy one of m's conflict zones.
  virtual const std::vector<int>& box_occupants(MovementId m) const = 0;
  // Index of the first vehicle on an approach link that has not crossed, or -1.
  virtual int lane_head(int approach_link) const = 0;
};

// Where a controller writes commands: one per vehicle index of the view. A sink may accept
// only the vehicles the controller drives (Vehicle::rl) or only the others, so a controller
// and the 'human' model can share a mixed-traffic world.
class CommandSink {
 public:
  enum class Accept : std::uint8_t { kAll, kControlled, kUncontrolled };
  explicit CommandSink(std::vector<Vehicle>& vehicles, Accept accept = Accept::kAll)
      : vehicles_(&vehicles), accept_(accept) {}
  void set(int vehicle_index, Command c) {
    Vehicle& v = (*vehicles_)[vehicle_index];
    if (accept_ == Accept::kAll || (accept_ == Accept::kControlled) == v.rl) v.command = c;
  }
  CommandSink with(Accept accept) const { return CommandSink(*vehicles_, accept); }

 private:
  std::vector<Vehicle>* vehicles_;
  Accept accept_;
};

// Called by the backend in its "controller actions" stage of every sub-step.
class CommandSource {
 public:
  virtual ~CommandSource() = default;
  virtual void command(const TrafficView& traffic, CommandSink& sink) = 0;
};

// Holds the commands already given (learned controllers act at decision steps only).
class HeldCommands final : public CommandSource {
 public:
  void command(const TrafficView&, CommandSink&) override {}
};

class Backend : public TrafficView {
 public:
  virtual void substep(CommandSource& source) = 0;
  // Runs the sub-steps of one decision interval.
  void advance_decision(CommandSource& source) {
    const int n = config().world.substeps_per_decision();
    for (int i = 0; i < n; ++i) substep(source);
  }
  virtual CommandSink command_sink() = 0;
  // Events since the last clear_events().
  virtual const StepEvents& events() const = 0;
  virtual void clear_events() = 0;
  // Starts a new decision interval for the applied-acceleration averages.
  virtual void begin_decision_interval() = 0;
  virtual Metrics metrics() const = 0;
  virtual std::int64_t steps() const = 0;  // sub-steps so far
};

}  // namespace sacrwb::sim
