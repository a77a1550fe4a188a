#include "rl/cycling_env.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fes::rl {

CyclingEnv::CyclingEnv(const CyclingModel& model, const CyclingEnvConfig& config)
    : model_(model), config_(config) {
  config_.muscles = std::clamp(config_.muscles, 1, kMaxMuscles);
  state_.emplace(model_, 0.0, 0.0);
  reset(0.0);
}

void CyclingEnv::reset(double crank_angle_rad) {
  state_->reset(model_, crank_angle_rad, 0.0);
  const float zero[kMaxMuscles] = {0.0f, 0.0f, 0.0f};
  observe(zero, zero);
  steps_ = 0;
}

float CyclingEnv::reward(double next_cadence_rad_s, const float* action, int muscles, double beta) {
  double penalty = 0.0;
  for (int i = 0; i < muscles; ++i) penalty += static_cast<double>(action[i]) * action[i];
  return static_cast<float>(next_cadence_rad_s - beta * penalty);
}

double randomStartAngle(std::mt19937_64& rng) {
  // 53 random bits -> [0, 1): the same value on every platform for a given engine state
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return u * 2.0 * std::numbers::pi;
}

EnvStep CyclingEnv::step(const float* action_right, const float* action_left) {
  EnvStep out;
  out.transitions[0].state = right_;
  out.transitions[1].state = left_;
  float right[kMaxMuscles] = {0.0f, 0.0f, 0.0f}, left[kMaxMuscles] = {0.0f, 0.0f, 0.0f};
  Excitation e;
  for (int i = 0; i < config_.muscles; ++i) {
    right[i] = std::clamp(action_right[i], 0.0f, 1.0f);
    left[i] = std::clamp(action_left[i], 0.0f, 1.0f);
    e.right[i] = right[i];
    e.left[i] = left[i];
  }
  fes::step(model_, *state_, e, config_.step_s);
  ++steps_;
  observe(right, left);
  const double cadence = state_->cadence();
  out.reward_right = reward(cadence, right, config_.muscles, config_.beta);
  out.reward_left = reward(cadence, left, config_.muscles, config_.beta);
  out.episode_over = steps_ >= config_.episode_steps;
  for (int i = 0; i < config_.muscles; ++i) {
    out.transitions[0].action[i] = right[i];
    out.transitions[1].action[i] = left[i];
  }
  out.transitions[0].reward = out.reward_right;
  out.transitions[1].reward = out.reward_left;
  out.transitions[0].next_state = right_;
  out.transitions[1].next_state = left_;
  return out;
}

std::vector<double> CyclingEnv::networkInputScale() const {
  std::vector<double> scale(static_cast<size_t>(stateDim()), 1.0);
  scale[2] = 1.0 / kTypicalCadenceRadS;  // s[2] is the cadence (observe)
  return scale;
}

void CyclingEnv::observe(const float* last_right, const float* last_left) {
  const double theta = state_->crankAngle();
  const auto s = static_cast<float>(std::sin(theta));
  const auto c = static_cast<float>(std::cos(theta));
  const auto w = static_cast<float>(state_->cadence());
  right_.values = {};
  left_.values = {};
  right_.values[0] = s;
  right_.values[1] = c;
  right_.values[2] = w;
  left_.values[0] = -s;
  left_.values[1] = -c;
  left_.values[2] = w;
  for (int i = 0; i < config_.muscles; ++i) {
    right_.values[3 + i] = last_right[i];
    left_.values[3 + i] = last_left[i];
  }
}

}  // namespace fes::rl
