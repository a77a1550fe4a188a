#include "rl/multi_step_returns.h"

#include <algorithm>
#include <stdexcept>

namespace fes::rl {

std::vector<MultiStepTransition> multiStepReturns(const std::vector<LegTransition>& transitions,
                                                  int steps, double gamma) {
  if (steps < 1) throw std::invalid_argument("multiStepReturns: steps must be at least 1");
  const std::size_t n = transitions.size();
  // continuation[k]: the same leg's next transition, or n where the chain ends
  std::vector<std::size_t> continuation(n, n);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t j = k + 1; j <= std::min(k + 2, n - 1); ++j) {
      if (transitions[j].state.values == transitions[k].next_state.values) {
        continuation[k] = j;
        break;
      }
    }
  }
  std::vector<MultiStepTransition> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    MultiStepTransition& m = out[k];
    m.transition = transitions[k];
    double ret = transitions[k].reward, discount = gamma;
    std::size_t last = k;
    for (int s = 1; s < steps && continuation[last] < n; ++s) {
      last = continuation[last];
      ret += discount * transitions[last].reward;
      discount *= gamma;
      ++m.steps;
    }
    m.transition.reward = static_cast<float>(ret);
    m.transition.next_state = transitions[last].next_state;
    m.bootstrap_discount = discount;
  }
  return out;
}

}  // namespace fes::rl
