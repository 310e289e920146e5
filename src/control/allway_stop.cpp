// 'allway_stop': an all-way stop. Every vehicle comes to a full stop at its line; the head of a
// lane then enters when no conflicting vehicle is inside the box short of clearing the zone
// they share and no conflicting lane head stopped at its line before it (equal stop times: the
// seeded coin). Unlike 'human' it has no gap acceptance and no right-before-left; unlike 'fcfs'
// nobody rolls through. SUMO's own rule of this name is 'sumo:allway_stop'.
//
// The worked example of docs/adding-a-controller.md: a controller in one file (its class has no
// header), registered by its entry in the table of src/control/registry.cpp.
#include <memory>

#include "sacrwb/control/controller.h"

namespace sacrwb::control {
namespace {

class AllwayStopController final : public Controller {
 public:
  std::string name() const override { return "allway_stop"; }

  void command(const sim::TrafficView& view, sim::CommandSink& sink) override {
    // Holds every vehicle behind the head of its lane; asks about each head (right turns,
    // which conflict with nothing, drive on).
    rules::for_each_lane(view, sink, [&](int head) {
      return view.vehicles()[head].stopped_at_line_s >= 0 && may_enter(view, head);
    });
  }

 private:
  static bool may_enter(const sim::TrafficView& view, int ego) {
    const sim::Layout& layout = view.layout();
    for (const sim::ConflictZone& z : layout.zones(view.vehicles()[ego].movement)) {
      if (rules::zone_blocked(view, z)) return false;
      const int foe = view.lane_head(layout.route(z.other).approach_link);
      if (foe < 0 || view.vehicles()[foe].movement != z.other) continue;
      if (view.vehicles()[foe].stopped_at_line_s >= 0 && stopped_first(view, foe, ego))
        return false;
    }
    return true;
  }

  // Vehicle a stopped at its line before vehicle b did.
  static bool stopped_first(const sim::TrafficView& view, int a, int b) {
    const double ta = view.vehicles()[a].stopped_at_line_s;
    const double tb = view.vehicles()[b].stopped_at_line_s;
    return ta < tb || (ta == tb && view.tiebreak(a) < view.tiebreak(b));
  }
};

}  // namespace

std::unique_ptr<Controller> make_allway_stop(const ControlConfig&) {
  return std::make_unique<AllwayStopController>();
}

}  // namespace sacrwb::control
