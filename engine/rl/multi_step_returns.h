#pragma once
// m-step returns along recorded sessions, for offline fine-tuning (rl/CQL.md, "Multi-step
// returns"). A session's transitions are one trajectory per leg; replacing each one-step
// reward by the discounted sum of the next m rewards of the same leg, and s' by the state
// m steps on, lets a difference in cadence that the data's patterns cause reach the
// actions that caused it in one backup instead of m, where with one-step targets it is
// absorbed by the cadence already in the state.
//
//   G = r(t) + g r(t+1) + ... + g^(m-1) r(t+m-1),   target y = G + g^m Q'(s(t+m), a')
//
// m <= steps: a chain ends where the next transition of the same leg does not start at
// this one's s' (bit-identical states: a session boundary, or steps discarded as
// assisted / start-up), and the return is then bootstrapped from there.
#include <vector>

#include "rl/cycling_env.h"

namespace fes::rl {

struct MultiStepTransition {
  LegTransition transition;         // reward = the m-step return G, next_state = s(t+m)
  int steps = 1;                    // m
  double bootstrap_discount = 0.0;  // g^m, what Q'(s(t+m), .) is multiplied by
};

// `transitions` in the order session::toTransitions writes them (per step the right leg,
// then the left leg; sessions one after another): the same leg's next transition is
// one of the next two entries. steps >= 1; steps = 1 returns the input with
// bootstrap_discount = gamma.
std::vector<MultiStepTransition> multiStepReturns(const std::vector<LegTransition>& transitions,
                                                  int steps, double gamma);

}  // namespace fes::rl
