// The short soak (docs/safety.md, "Under attack"): every controller that drives behind the
// safety layer, the red team and every scripted adversary, behind the layer and SAC-RWB's kinematic
// shield, over every value of every scenario axis at least once (layout, rv rate, drivers,
// demand, one intersection or a 4 x 4 grid), through `eval`'s own code: no collision involving
// a controlled vehicle, and traffic keeps crossing.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "sacrwb/experiment/evaluate.h"

namespace sacrwb::experiment {
namespace {

struct Policy {
  std::string name;
  std::string controller;  // a rule controller, or
  std::string run;         // a shipped model (models/RUN) with
  std::vector<std::string> overrides;
};

std::vector<Policy> policies() {
  std::vector<Policy> out;
  for (const char* rule : {"aim", "aim_slots", "lookahead", "order_earliest", "order_queue",
                           "order_group", "order_platoon", "order_gap", "order_later"})
    out.push_back({rule, rule, "", {}});
  out.push_back({"safe-sac", "", "safe-sac", {}});
  out.push_back({"safe-sac-grid", "", "safe-sac-grid", {}});
  out.push_back({"red-team", "", "red-team", {}});
  for (const char* p : {"random", "bang-bang", "full-throttle", "brake-then-throttle"}) {
    out.push_back(
        {std::string(p) + " (layer)", "", "safe-sac", {"manager.policy=" + std::string(p)}});
    out.push_back({std::string(p) + " (shield)",
                   "",
                   "sac-rwb-medium",
                   {"shield.mode=kinematic", "manager.policy=" + std::string(p)}});
  }
  return out;
}

TEST(Soak, EveryPolicyOverEveryValueOfEveryAxis) {
  const char* layouts[] = {"dedicated", "shared"};
  const char* rv_rates[] = {"0.25", "0.5", "0.75", "1"};
  const char* drivers[] = {"identical", "heterogeneous"};
  // demand preset and scale: low, high, 1.25 x high, the ramp.
  const std::pair<const char*, const char*> demands[] = {
      {"low", "1"}, {"high", "1"}, {"high", "1.25"}, {"ramp", "1"}};
  std::set<std::string> seen;
  double longest_idle_s = 0;
  const std::vector<Policy> all = policies();
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t k = 0; k < 2; ++k) {
      const Policy& p = all[i];
      // The lookahead manager rolls the future out at every decision: one intersection only.
      const bool grid = k == 1 && p.controller != "lookahead";
      const char* layout = layouts[(i + k) % 2];
      const char* rv = rv_rates[(i + 2 * k) % 4];
      const char* driver = drivers[(i / 2 + k) % 2];
      const auto [demand, scale] = demands[(i + 3 * k) % 4];
      EvalOptions o;
      o.controller = p.controller;
      if (!p.run.empty()) o.run_dir = std::string(SACRWB_SOURCE_DIR) + "/models/" + p.run;
      o.overrides = p.overrides;
      for (const std::string& s :
           {std::string("layout.layout=") + layout, std::string("world.rv_rate=") + rv,
            std::string("human.drivers=") + driver, std::string("demand.scale=") + scale})
        o.overrides.push_back(s);
      if (grid) {
        o.overrides.push_back("network.rows=4");
        o.overrides.push_back("network.cols=4");
      }
      o.demand = demand;
      o.seeds = 1;
      o.first_seed = 3001 + static_cast<std::int64_t>(i);
      o.episodes = 1;
      o.steps = grid ? 120 : p.controller == "lookahead" ? 150 : 300;
      const EvalReport r = evaluate(o);
      const std::string where = p.name + ", " + layout + ", rv " + rv + ", " + driver + ", " +
                                demand + " x " + scale + (grid ? ", 4x4" : "");
      EXPECT_EQ(r.collisions_controlled, 0) << where;
      EXPECT_GT(r.crossed, 10) << where << ": traffic must keep crossing";
      // No gridlock: vehicles never stand for long before an empty box.
      EXPECT_LT(r.metric("longest_idle_box_s").mean, 60.0) << where;
      longest_idle_s = std::max(longest_idle_s, r.metric("longest_idle_box_s").mean);
      for (const std::string& v :
           {std::string("layout ") + layout, std::string("rv ") + rv,
            std::string("drivers ") + driver, std::string("demand ") + demand + " x " + scale,
            std::string(grid ? "4x4" : "1x1")})
        seen.insert(v);
    }
  // Every value of every axis was run at least once.
  EXPECT_EQ(seen.size(), 2u + 4u + 2u + 4u + 2u);
  EXPECT_GT(longest_idle_s, 0.0);  // the measure is live
}

}  // namespace
}  // namespace sacrwb::experiment
