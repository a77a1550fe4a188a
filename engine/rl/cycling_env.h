#pragma once
// The paper's RL environment around the customised model: 50 ms steps, 100-step
// episodes from a random crank angle at zero cadence; one right-leg policy drives both
// legs, the left leg seeing the crank rotated by 180 deg:
//   s_right = [ sin th,  cos th, th_dot, a_right(t-1)]
//   s_left  = [-sin th, -cos th, th_dot, a_left(t-1)]
// reward r = th_dot(t+1) - beta * sum_i a_i(t)^2 for each leg: two transitions per step.
#include <array>
#include <optional>
#include <random>
#include <vector>

#include "model/cycling_state.h"

namespace fes::rl {

inline constexpr int kMaxMuscles = 3;
inline constexpr int kMaxStateDim = 3 + kMaxMuscles;

struct CyclingEnvConfig {
  int muscles = 2;          // 2: quadriceps + hamstrings; 3: + gluteus maximus
  double beta = 1.0;        // action penalty weight (larger = more economical)
  int episode_steps = 100;  // 5 s at 50 ms
  double step_s = 0.05;
};

struct LegState {
  std::array<float, kMaxStateDim> values{};  // first stateDim() entries are used
};

// One experience tuple (s, a, r, s') of one leg, in that leg's own frame of reference.
struct LegTransition {
  LegState state;
  std::array<float, kMaxMuscles> action{};
  float reward = 0.0f;
  LegState next_state;
};

struct EnvStep {
  float reward_right = 0.0f;
  float reward_left = 0.0f;
  bool episode_over = false;  // time limit reached (a truncation, not a terminal state)
  std::array<LegTransition, 2> transitions;  // right leg, then left leg
};

// Start angle of a training episode: uniform over [0, 2 pi).
double randomStartAngle(std::mt19937_64& rng);

class CyclingEnv {
 public:
  CyclingEnv(const CyclingModel& model, const CyclingEnvConfig& config);

  int stateDim() const { return 3 + config_.muscles; }
  int actionDim() const { return config_.muscles; }
  const CyclingEnvConfig& config() const { return config_; }

  // Starts an episode at `crank_angle_rad`, zero cadence, previous actions zero.
  void reset(double crank_angle_rad);
  // Applies the right and left actions (each actionDim() values, clamped to [0, 1])
  // for one step.
  EnvStep step(const float* action_right, const float* action_left);

  const LegState& rightState() const { return right_; }
  const LegState& leftState() const { return left_; }
  double crankAngle() const { return state_->crankAngle(); }
  double cadence() const { return state_->cadence(); }
  int stepsTaken() const { return steps_; }

  static float reward(double next_cadence_rad_s, const float* action, int muscles, double beta);
  // Input normalisation for the agent's networks (SacConfig::state_scale): the cadence
  // divided by a typical 5 rad/s (48 RPM), so that every input is of order 1 like the
  // sines and the activations. The state itself stays in rad/s.
  static constexpr double kTypicalCadenceRadS = 5.0;
  std::vector<double> networkInputScale() const;

 private:
  void observe(const float* last_right, const float* last_left);

  const CyclingModel& model_;
  CyclingEnvConfig config_;
  std::optional<CyclingState> state_;
  LegState right_, left_;
  int steps_ = 0;
};

}  // namespace fes::rl
