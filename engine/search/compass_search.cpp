#include "search/compass_search.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace fes {

int wrap360(int deg) { return ((deg % 360) + 360) % 360; }

std::vector<EdgePoint> compassPoll(const EdgePoint& x, int step, const PollOptions& options,
                                   const EdgePoint* previous) {
  std::vector<EdgePoint> out;
  auto add = [&](const EdgePoint& p) {
    if (p != x && std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  };
  auto feasible = [&](int w) { return w >= options.min_width_deg && w <= options.max_width_deg; };
  const std::size_t n = x.on.size();
  // one move of window i by d deg: the whole window, its ON edge (OFF stays) or its OFF edge
  auto whole = [&](std::size_t i, int d) {
    EdgePoint p = x;
    p.on[i] = wrap360(x.on[i] + d);
    add(p);
  };
  auto onEdge = [&](std::size_t i, int d) {
    EdgePoint p = x;
    p.on[i] = wrap360(x.on[i] + d);
    p.width[i] = x.width[i] - d;
    if (feasible(p.width[i])) add(p);
  };
  auto offEdge = [&](std::size_t i, int d) {
    EdgePoint p = x;
    p.width[i] = x.width[i] + d;
    if (feasible(p.width[i])) add(p);
  };
  const bool later_first = options.order == PollOrder::kLaterFirstEdgeByEdge;
  const int first = later_first ? step : -step;
  for (std::size_t i = 0; i < n; ++i) {
    if (options.same_widths) {
      whole(i, first);
      whole(i, -first);
    } else if (later_first) {
      onEdge(i, first);
      onEdge(i, -first);
      offEdge(i, first);
      offEdge(i, -first);
    } else {
      onEdge(i, first);
      offEdge(i, first);
      onEdge(i, -first);
      offEdge(i, -first);
    }
  }
  for (const int d : {first, -first}) {  // every window together, earlier or later
    EdgePoint p = x;
    for (std::size_t i = 0; i < n; ++i) p.on[i] = wrap360(x.on[i] + d);
    add(p);
  }
  if (options.extrapolate && previous != nullptr) {
    EdgePoint p = x;
    for (std::size_t i = 0; i < n; ++i) {
      int d = wrap360(x.on[i] - previous->on[i]);  // the last move the short way round
      if (d > 180) d -= 360;
      p.on[i] = wrap360(x.on[i] + 2 * d);
      const int w = x.width[i] + 2 * (x.width[i] - previous->width[i]);
      p.width[i] = std::min(std::max(w, options.min_width_deg), options.max_width_deg);
    }
    add(p);
  }
  return out;
}

CompassResult compassSearch(const EdgePoint& start, double start_value,
                            const BatchObjective& objective, const std::function<bool()>& stop,
                            const CompassOptions& options) {
  if (options.last_step_deg < 1) {
    throw std::invalid_argument("compass search: the last step must be at least 1 deg");
  }
  CompassResult r{start, start_value, 0};
  EdgePoint previous;
  bool moved = false;
  for (int step = options.first_step_deg; step >= options.last_step_deg;) {
    if (stop && stop()) break;
    const std::vector<EdgePoint> poll =
        compassPoll(r.best, step, options.poll, moved ? &previous : nullptr);
    const std::vector<double> v = objective(poll);
    ++r.polls;
    if (v.size() != poll.size()) {
      throw std::invalid_argument("compass search: the objective must score every candidate");
    }
    // the best improving scored point, the first one on ties
    std::ptrdiff_t taken = -1;
    for (std::size_t k = 0; k < poll.size(); ++k) {
      if (!std::isnan(v[k]) && v[k] > r.value + options.min_improvement &&
          (taken < 0 || v[k] > v[static_cast<std::size_t>(taken)])) {
        taken = static_cast<std::ptrdiff_t>(k);
      }
    }
    if (taken >= 0) {
      previous = r.best;
      r.best = poll[static_cast<std::size_t>(taken)];
      r.value = v[static_cast<std::size_t>(taken)];
      moved = true;
    } else {
      step /= 2;
      moved = false;
    }
  }
  return r;
}

}  // namespace fes
