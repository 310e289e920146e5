// The rule controllers by name: one line each in the table below. An explicit table (not
// self-registering static objects, which a static library may leave out at link time) is the
// one list that --controller, help texts, error messages and tests read.
#include <memory>
#include <string>
#include <vector>

#include "sacrwb/control/aim.h"
#include "sacrwb/control/controller.h"
#include "sacrwb/control/fcfs.h"
#include "sacrwb/control/human.h"
#include "sacrwb/control/idm_controller.h"
#include "sacrwb/control/lookahead.h"
#include "sacrwb/control/ordering.h"
#include "sacrwb/control/signal.h"
#include "sacrwb/core/error.h"

namespace sacrwb::control {

// Controllers written in one source file, without a header, define their factory there.
std::unique_ptr<Controller> make_allway_stop(const ControlConfig& cfg);

namespace {

template <class C>
std::unique_ptr<Controller> make(const ControlConfig&) {
  return std::make_unique<C>();
}

// A controller built from its own section of ControlConfig.
template <class C, auto kSection>
std::unique_ptr<Controller> make_from(const ControlConfig& cfg) {
  return std::make_unique<C>(cfg.*kSection);
}

// 'aim' drives behind the safety layer, which predicts the human drivers around it.
std::unique_ptr<Controller> make_aim(const ControlConfig& cfg) {
  return std::make_unique<AimController>(cfg.aim, cfg.guard, cfg.human);
}
std::unique_ptr<Controller> make_aim_slots(const ControlConfig& cfg) {
  return std::make_unique<AimController>(cfg.aim, cfg.guard, cfg.human, true);
}

template <OrderRule kRule>
std::unique_ptr<Controller> make_ordered(const ControlConfig& cfg) {
  return std::make_unique<OrderedAimController>(kRule, cfg);
}
std::unique_ptr<Controller> make_lookahead(const ControlConfig& cfg) {
  return std::make_unique<LookaheadController>(cfg);
}

}  // namespace

const std::vector<RuleControllerEntry>& rule_controllers() {
  static const std::vector<RuleControllerEntry> table = {
      {"idm", make<IdmController>, "",
       "no intersection control: IDM car-following and in-box yielding only"},
      {"human", make_from<HumanController, &ControlConfig::human>, "human",
       "human drivers at an all-way yield: stop, then gap acceptance"},
      {"fcfs", make<FcfsController>, "",
       "first come, first served (the paper's baseline): first at the line goes first"},
      {"signal", make_from<SignalController, &ControlConfig::signal>, "signal",
       "fixed-time four-phase signal with protected left turns"},
      {"aim", make_aim, "aim guard",
       "reservation-based FCFS (Dresner & Stone): time windows in the conflict zones"},
      {"aim_slots", make_aim_slots, "aim guard",
       "'aim' with timed slots: a request that does not fit now gets the earliest later slot, "
       "reached by slowing early instead of stopping at the line"},
      {"allway_stop", make_allway_stop, "",
       "all-way stop: every vehicle stops at its line; first to stop goes first"},
      {"order_earliest", make_ordered<OrderRule::kEarliest>, "aim guard ordering",
       "'aim_slots', the head due first at its line asking first"},
      {"order_queue", make_ordered<OrderRule::kLongestQueue>, "aim guard ordering",
       "'aim_slots', the head of the longest lane asking first"},
      {"order_group", make_ordered<OrderRule::kGroup>, "aim guard ordering",
       "'aim_slots' serving the compatible group with the longest queues; heads in conflict "
       "with it wait"},
      {"order_platoon", make_ordered<OrderRule::kPlatoon>, "aim guard ordering",
       "'aim_slots' keeping the group now passing going while its queue lasts"},
      {"order_gap", make_ordered<OrderRule::kHumanGap>, "aim guard ordering",
       "'aim_slots'; heads in conflict with the human driver standing longest at its line wait"},
      {"order_later", make_ordered<OrderRule::kLater>, "aim guard ordering",
       "'aim_slots'; the farthest head in conflict with another waits"},
      {"lookahead", make_lookahead, "aim guard ordering lookahead human",
       "plans the order of passage: rolls candidate orders out in sampled futures with the "
       "simulator and applies the best (docs/ordering.md)"},
  };
  return table;
}

std::vector<std::string> RuleControllerEntry::sections() const {
  std::vector<std::string> out;
  std::string word;
  for (const char* c = config_sections;; ++c) {
    if (*c == ' ' || *c == '\0') {
      if (!word.empty()) out.push_back(word);
      word.clear();
      if (*c == '\0') break;
    } else {
      word += *c;
    }
  }
  return out;
}

const RuleControllerEntry* find_rule_controller(const std::string& name) {
  for (const RuleControllerEntry& e : rule_controllers())
    if (name == e.name) return &e;
  return nullptr;
}

std::vector<std::string> rule_controller_names() {
  std::vector<std::string> names;
  for (const RuleControllerEntry& e : rule_controllers()) names.emplace_back(e.name);
  return names;
}

std::string rule_controller_list(const std::string& separator) {
  std::string out;
  for (const RuleControllerEntry& e : rule_controllers()) {
    if (!out.empty()) out += separator;
    out += e.name;
  }
  return out;
}

std::unique_ptr<Controller> make_rule_controller(const std::string& name,
                                                 const ControlConfig& cfg) {
  const RuleControllerEntry* e = find_rule_controller(name);
  if (!e)
    throw ConfigError(
        "", "",
        "--controller: unknown controller '" + name + "'; allowed: " + rule_controller_list(", "));
  return e->make(cfg);
}

}  // namespace sacrwb::control
