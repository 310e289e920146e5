#include "sacrwb/env/social_tail.h"

#include <utility>

#include "sacrwb/core/error.h"

namespace sacrwb::env {

SocialTail::SocialTail(std::int64_t steps, double gamma, double weight)
    : steps_(steps), gamma_(gamma), weight_(weight) {
  if (steps < 0) throw Error("SocialTail: steps must be >= 0, got " + std::to_string(steps));
  if (!(gamma >= 0.0 && gamma < 1.0))
    throw Error("SocialTail: gamma must be in [0, 1), got " + std::to_string(gamma));
}

void SocialTail::hold(int node, HeldTransition t) {
  held_.push_back({node, 0, gamma_, std::move(t)});
}

void SocialTail::close(Held& h, double social) const {
  h.t.reward += weight_ * h.discount / (1.0 - gamma_) * social;
}

std::vector<HeldTransition> SocialTail::advance(const std::vector<double>& social) {
  std::vector<HeldTransition> out;
  for (Held& h : held_) {
    const double s = social.at(static_cast<std::size_t>(h.node));
    h.t.reward += weight_ * h.discount * s;
    h.discount *= gamma_;
    ++h.steps;
  }
  // Held in order and each advanced once per step: the oldest reach N first.
  while (!held_.empty() && held_.front().steps >= steps_) {
    Held& h = held_.front();
    close(h, social.at(static_cast<std::size_t>(h.node)));
    out.push_back(std::move(h.t));
    held_.pop_front();
  }
  return out;
}

std::vector<HeldTransition> SocialTail::release_all(const std::vector<double>& social) {
  std::vector<HeldTransition> out;
  for (Held& h : held_) {
    close(h, social.at(static_cast<std::size_t>(h.node)));
    out.push_back(std::move(h.t));
  }
  held_.clear();
  return out;
}

}  // namespace sacrwb::env
