#include "sacrwb/control/controller.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "sacrwb/core/error.h"

namespace sacrwb::control {

void HumanConfig::visit(config::Visitor& v) {
  v.real("critical_gap_s", critical_gap_s, 0.0, 20.0,
         "Gap acceptance: a moving foe due at the shared conflict zone within this time "
         "blocks entry, s.");
  v.real("braking_decel_mps2", braking_decel_mps2, 0.0, 10.0,
         "A foe decelerating harder than this is taken to be stopping at its line, m/s^2.");
  v.choice("drivers", drivers, kDriverMixes,
           "identical: every driver has critical_gap_s and no reaction time; heterogeneous: "
           "each draws its critical gap and reaction time from a triangular distribution on "
           "[min, max].");
  v.real("critical_gap_min_s", critical_gap_min_s, 0.0, 20.0,
         "Heterogeneous drivers: smallest critical gap, s.");
  v.real("critical_gap_max_s", critical_gap_max_s, 0.0, 20.0,
         "Heterogeneous drivers: largest critical gap, s.");
  v.real("reaction_min_s", reaction_min_s, 0.0, 10.0,
         "Heterogeneous drivers: shortest time stopped at the line before going, s.");
  v.real("reaction_max_s", reaction_max_s, 0.0, 10.0,
         "Heterogeneous drivers: longest time stopped at the line before going, s.");
}

void HumanConfig::validate() const {
  config::check_ranges([this](config::Visitor& v) { const_cast<HumanConfig*>(this)->visit(v); });
  if (critical_gap_min_s > critical_gap_max_s)
    throw ConfigError("", "human.critical_gap_min_s",
                      "must not exceed human.critical_gap_max_s (" +
                          std::to_string(critical_gap_max_s) + "), got " +
                          std::to_string(critical_gap_min_s));
  if (reaction_min_s > reaction_max_s)
    throw ConfigError("", "human.reaction_min_s",
                      "must not exceed human.reaction_max_s (" + std::to_string(reaction_max_s) +
                          "), got " + std::to_string(reaction_min_s));
}

DriverTraits HumanConfig::most_aggressive() const {
  if (drivers == DriverMix::kIdentical) return {critical_gap_s, 0.0};
  return {critical_gap_min_s, reaction_min_s};
}

DriverTraits HumanConfig::most_cautious() const {
  if (drivers == DriverMix::kIdentical) return {critical_gap_s, 0.0};
  return {critical_gap_max_s, reaction_max_s};
}

namespace {

// splitmix64: a well-mixed 64-bit value from any 64-bit input.
std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

double unit_interval(std::uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

// Symmetric triangular on [lo, hi]: the mean of two uniforms.
double triangular(double lo, double hi, std::uint64_t& state) {
  state = mix64(state);
  const double u1 = unit_interval(state);
  state = mix64(state);
  const double u2 = unit_interval(state);
  return lo + (hi - lo) * 0.5 * (u1 + u2);
}

}  // namespace

DriverTraits HumanConfig::traits(double tiebreak) const {
  if (drivers == DriverMix::kIdentical) return {critical_gap_s, 0.0};
  std::uint64_t state;
  std::memcpy(&state, &tiebreak, sizeof state);
  const double gap = triangular(critical_gap_min_s, critical_gap_max_s, state);
  const double reaction = triangular(reaction_min_s, reaction_max_s, state);
  return {gap, reaction};
}

void GuardConfig::visit(config::Visitor& v) {
  v.real("human_buffer_s", human_buffer_s, 0.0, 10.0,
         "Safety layer: added on both sides of a human driver's predicted occupancy of a "
         "conflict zone, s.");
}

void GuardConfig::validate() const {
  config::check_ranges([this](config::Visitor& v) { const_cast<GuardConfig*>(this)->visit(v); });
}

void ControlConfig::visit(config::Visitor& v) {
  v.section("human", human, "The 'human' controller (gap acceptance at an all-way yield).");
  v.section("guard", guard,
            "The safety layer that keeps controlled vehicles clear of human drivers ('aim', "
            "shield.mode kinematic and both).");
  v.section("signal", signal, "The 'signal' controller (fixed-time, protected lefts).");
  v.section("aim", aim, "The 'aim' controller (reservation-based FCFS, Dresner & Stone).");
  v.section("ordering", ordering,
            "Orders of passage behind 'aim_slots' (the 'order_*' controllers and the lookahead "
            "manager's candidates).");
  v.section("lookahead", lookahead,
            "The 'lookahead' manager: scores orders of passage with the simulator.");
}

namespace rules {

bool decision_due(const sim::TrafficView& view) {
  const double dt = view.config().world.dt_s;
  return std::fmod(view.time_s() + 0.5 * dt, view.config().world.decision_interval_s) < dt;
}

bool zone_blocked(const sim::TrafficView& view, const sim::ConflictZone& z, sim::VehicleId ignore) {
  const auto& vehicles = view.vehicles();
  for (int idx : view.box_occupants(z.other))
    if (vehicles[idx].d_m < z.other_end_m && vehicles[idx].id != ignore) return true;
  return false;
}

}  // namespace rules
}  // namespace sacrwb::control
