// Intelligent Driver Model (Treiber, Hennecke & Helbing 2000), the paper's car-following
// model (Table I):  a = a_max [1 - (v/v0)^4 - (s*/s)^2],
//                   s* = s0 + max(0, v T + v dv / (2 sqrt(a_max b))),  dv = v - v_leader.
// Units: m, m/s, m/s^2.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sacrwb::sim {

struct IdmParams {
  double a_max_mps2 = 3.0;
  double time_headway_s = 1.5;
  double b_comfort_mps2 = 5.0;
  double s0_m = 10.0;
  double v0_mps = 10.0;

  // 1 / (2 sqrt(a_max b)), the coefficient of the approach term, computed once.
  double approach_coeff() const { return 0.5 / std::sqrt(a_max_mps2 * b_comfort_mps2); }
};

// IdmParams with the derived constants cached for the simulator's hot loop.
struct IdmModel {
  IdmParams p;
  double inv_v0 = 0.1, approach = 0.0;
  IdmModel() : IdmModel(IdmParams{}) {}
  explicit IdmModel(const IdmParams& params)
      : p(params), inv_v0(1.0 / params.v0_mps), approach(params.approach_coeff()) {}

  double accel(double v, double gap_m, double v_leader, double s0) const {
    const double r = v * inv_v0;
    const double r2 = r * r;
    double a = p.a_max_mps2 * (1.0 - r2 * r2);
    if (gap_m < std::numeric_limits<double>::infinity()) {
      const double dyn = v * p.time_headway_s + v * (v - v_leader) * approach;
      const double q = (s0 + std::max(0.0, dyn)) / std::max(gap_m, 1e-3);
      a -= p.a_max_mps2 * q * q;
    }
    return a;
  }
  double accel(double v, double gap_m, double v_leader) const {
    return accel(v, gap_m, v_leader, p.s0_m);
  }
};

inline constexpr double kNoLeaderGap_m = std::numeric_limits<double>::infinity();

// Free-road term only.
inline double idm_free(const IdmParams& p, double v) {
  const double r = v / p.v0_mps;
  const double r2 = r * r;
  return p.a_max_mps2 * (1.0 - r2 * r2);
}

// Acceleration behind a leader at bumper-to-bumper gap `gap_m` moving at `v_leader`, with jam
// distance s0 (passed explicitly so the stop line and yielding can use a small jam gap).
inline double idm_accel(const IdmParams& p, double v, double gap_m, double v_leader, double s0) {
  const double r = v / p.v0_mps;
  const double r2 = r * r;
  double a = p.a_max_mps2 * (1.0 - r2 * r2);
  if (gap_m < kNoLeaderGap_m) {
    const double dyn = v * p.time_headway_s +
                       v * (v - v_leader) / (2.0 * std::sqrt(p.a_max_mps2 * p.b_comfort_mps2));
    const double s_star = s0 + std::max(0.0, dyn);
    const double g = std::max(gap_m, 1e-3);
    const double q = s_star / g;
    a -= p.a_max_mps2 * q * q;
  }
  return a;
}

inline double idm_accel(const IdmParams& p, double v, double gap_m, double v_leader) {
  return idm_accel(p, v, gap_m, v_leader, p.s0_m);
}

// Insertion rule shared by every backend: the fastest speed (in 1 m/s steps, at most v0) at
// which IDM needs no more than comfortable braking behind a leader at `gap_m`.
inline double insertion_speed_mps(const IdmModel& idm, double gap_m, double v_leader_mps) {
  double speed = idm.p.v0_mps;
  while (speed > 0 && idm.accel(speed, gap_m, v_leader_mps) < -idm.p.b_comfort_mps2)
    speed = std::max(0.0, speed - 1.0);
  return speed;
}

}  // namespace sacrwb::sim
