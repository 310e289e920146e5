// 'signal': a fixed-time four-phase signal with protected left turns (docs/baselines.md):
// N/S straight, N/S left, E/W straight, E/W left, each green -> yellow -> all-red. On yellow a
// vehicle that can stop comfortably holds; one that cannot goes (the dilemma zone). A vehicle
// with green still waits while a conflicting vehicle is inside the box short of clearing the
// zone they share (drivers do not enter an occupied crossing). Right turns run freely.
#pragma once

#include <array>

#include "sacrwb/control/controller.h"

namespace sacrwb::control {

class SignalController final : public Controller {
 public:
  enum class Light : std::uint8_t { kRed, kGreen, kYellow };
  static constexpr int kPhases = 4;

  explicit SignalController(const SignalConfig& cfg) : cfg_(cfg) {}
  std::string name() const override { return "signal"; }
  void command(const sim::TrafficView& view, sim::CommandSink& sink) override;

  double cycle_s() const { return kPhases * (cfg_.green_s + cfg_.yellow_s + cfg_.all_red_s); }
  // Phase (0..3) serving a controlled movement: N/S GS, N/S GL, E/W GS, E/W GL.
  static int phase_of(sim::MovementId m);
  Light light(sim::MovementId m, double t_s) const;

 private:
  SignalConfig cfg_;
};

}  // namespace sacrwb::control
