// The one contract every simulation backend implements (the built-in World, SUMO), and the
// read-only view of traffic that controllers and the environment are given. A controller sees
// only this view: positions, speeds and timestamps a roadside unit could know
// (ObservedVehicle), the layout, and two named extras below (the leader measurement and the
// seeded tie-break coin).
#pragma once

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <vector>

#include "sacrwb/sim/config.h"
#include "sacrwb/sim/layout.h"
#include "sacrwb/sim/metrics.h"
#include "sacrwb/sim/vehicle.h"

namespace sacrwb::sim {

// The observable part of a backend's vehicle records, read-only and in index order: element
// i is `const ObservedVehicle&` bound to record i (no copy).
class ObservedVehicles {
 public:
  class Iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = ObservedVehicle;
    using difference_type = std::ptrdiff_t;
    using pointer = const ObservedVehicle*;
    using reference = const ObservedVehicle&;

    Iterator() = default;
    explicit Iterator(std::vector<Vehicle>::const_iterator it) : it_(it) {}
    reference operator*() const { return *it_; }
    pointer operator->() const { return &*it_; }
    Iterator& operator++() {
      ++it_;
      return *this;
    }
    Iterator operator++(int) {
      Iterator old = *this;
      ++it_;
      return old;
    }
    bool operator==(const Iterator& o) const { return it_ == o.it_; }
    bool operator!=(const Iterator& o) const { return it_ != o.it_; }

   private:
    std::vector<Vehicle>::const_iterator it_;
  };

  explicit ObservedVehicles(const std::vector<Vehicle>& records) : records_(&records) {}
  std::size_t size() const { return records_->size(); }
  bool empty() const { return records_->empty(); }
  const ObservedVehicle& operator[](std::size_t i) const { return (*records_)[i]; }
  Iterator begin() const { return Iterator(records_->begin()); }
  Iterator end() const { return Iterator(records_->end()); }

 private:
  const std::vector<Vehicle>* records_;
};

// The vehicle ahead on a vehicle's own path and the bumper-to-bumper gap to it.
struct Leader {
  VehicleId id = kNoVehicle;
  double gap_m = std::numeric_limits<double>::infinity();  // infinite: none within look-ahead
  double speed_mps = 0;
};

// Indices into a backend's vehicles (TrafficView::box_occupants): a view of the backend's own
// storage, valid until its next sub-step.
struct IndexRange {
  const int* first = nullptr;
  const int* last = nullptr;
  static IndexRange of(const std::vector<int>& v) { return {v.data(), v.data() + v.size()}; }
  const int* begin() const { return first; }
  const int* end() const { return last; }
  std::size_t size() const { return static_cast<std::size_t>(last - first); }
  bool empty() const { return first == last; }
  int operator[](std::size_t i) const { return first[i]; }
};

class TrafficView {
 public:
  virtual ~TrafficView() = default;
  virtual const Layout& layout() const = 0;
  virtual const ScenarioConfig& config() const = 0;
  virtual double time_s() const = 0;
  // What a roadside unit could know of every live vehicle, in index order.
  ObservedVehicles vehicles() const { return ObservedVehicles(vehicle_records()); }
  // The leader of vehicle `index` on its own path, as the backend found it from positions this
  // sub-step: what a roadside unit measures as the gap to the vehicle ahead.
  Leader leader(int index) const {
    const Vehicle& v = vehicle_records()[index];
    return {v.leader, v.gap_m, v.leader_speed_mps};
  }
  // The seeded coin of vehicle `index`: uniform in [0, 1), drawn once when the backend inserted
  // it. Not a measurement: a rule that must break an exact tie (FCFS's equal timestamps, the
  // 'human' drivers' four-way tie) tosses this coin, so a run is reproducible from its seed.
  double tiebreak(int index) const { return vehicle_records()[index].tiebreak; }
  // Index into vehicles() of a live vehicle, or -1.
  virtual int index_of(VehicleId id) const = 0;
  // Indices of the vehicles of movement m whose front is in [0, box length + vehicle length):
  // everything that may occupy one of m's conflict zones.
  virtual IndexRange box_occupants(MovementId m) const = 0;
  // Index of the first vehicle on an approach link that has not crossed, or -1.
  virtual int lane_head(int approach_link) const = 0;
  // Road beyond the box on the exit of vehicle `index` that is still free, m: up to the rear
  // of the last vehicle on the lane it will drive in, less the room (length plus jam
  // distance) of the vehicles already in the box or granted toward that lane. Infinite when
  // the exit leaves the network (nothing queues there). A rule controller lets a vehicle go
  // only when its own room fits, so nobody stops in a box it cannot leave.
  virtual double exit_space_m(int index) const {
    (void)index;
    return std::numeric_limits<double>::infinity();
  }
  // True while a vehicle from another lane of the same exit road, in the box or granted, is
  // bound for the lane vehicle `index` will take next and has not merged into it yet (a
  // network's weaving section). Reservation plans cannot foresee that merge, so they wait.
  virtual bool merge_pending(int index) const {
    (void)index;
    return false;
  }

 protected:
  // The backend's whole records, index for index with vehicles(); a view hands out only their
  // observable part (and the two extras above).
  virtual const std::vector<Vehicle>& vehicle_records() const = 0;
};

// Where a controller writes commands: one per vehicle index of the view. A sink may accept
// only the vehicles the controller drives (Vehicle::controlled) or only the others, so a controller
// and the 'human' model can share a mixed-traffic world.
class CommandSink {
 public:
  enum class Accept : std::uint8_t { kAll, kControlled, kUncontrolled };
  explicit CommandSink(std::vector<Vehicle>& vehicles, Accept accept = Accept::kAll)
      : vehicles_(&vehicles), accept_(accept) {}
  void set(int vehicle_index, Command c) {
    Vehicle& v = (*vehicles_)[vehicle_index];
    if (accept_ == Accept::kAll || (accept_ == Accept::kControlled) == v.controlled) v.command = c;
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
  // True when command() touches nothing but this source's own state, the view and the sink, so
  // that the sources of a grid's intersections may run at once (network.threads).
  virtual bool concurrent() const { return false; }
};

// Holds the commands already given (learned controllers act at decision steps only).
class HeldCommands final : public CommandSource {
 public:
  void command(const TrafficView&, CommandSink&) override {}
};

class Backend : public TrafficView {
 public:
  // The whole records, the backend's bookkeeping included, for the code that runs the backend
  // (the environment reads acc_integral; tests read the leader cache). Controllers are given a
  // TrafficView and do not see them.
  using TrafficView::vehicle_records;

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
