// Direct search of ON/OFF crank angles (engine/search/README.md): a seeded rank-1 lattice
// over the quadriceps and hamstrings window centres, (three muscles) a sweep of the
// gluteus maximus centre, then compass search with shrinking steps on every window's ON
// and OFF edge and a rotation of the whole pattern, restarted from distinct
// good lattice points while the budget lasts; the best optima are scored with the final
// protocol.
#include "search/direct_search.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/parallel.h"
#include "search/compass_search.h"

namespace fes {

namespace {

constexpr int kMaxMuscles = 3;
constexpr double kNotEvaluated = std::numeric_limits<double>::quiet_NaN();
constexpr double kImprovement = 1e-9;  // RPM; a move must beat the incumbent by more
constexpr double kStage1Share = 0.4;   // of the budget spent on the coarse lattice
constexpr int kGluteSweep = 12;        // gluteus maximus centres tried per local start
constexpr int kFinalCandidates = 3;    // optima re-scored with the final protocol
constexpr int kMinStep = 2;            // deg; the compass search stops below this step

// A candidate (EdgePoint, compass_search.h): per searched muscle (quadriceps, hamstrings,
// gluteus maximus) the whole-degree ON angle in [0, 360) and the width in whole degrees
// (0: the muscle is not stimulated, the gluteus maximus in stage 1 of a three-muscle search).
using Point = EdgePoint;

// Circular distance of two angles, deg in [0, 180].
int circularDistance(int a, int b) {
  const int d = wrap360(a - b);
  return std::min(d, 360 - d);
}

Pattern toPattern(const Point& p, int muscles) {
  Pattern pattern;
  pattern.name = "direct_search";
  pattern.description =
      "Direct search of ON/OFF crank angles (engine/search): mean cadence over start angles.";
  for (int i = 0; i < muscles; ++i) {
    if (p.width[i] == 0) continue;  // not stimulated (stage 1 of a three-muscle search)
    pattern.muscles.push_back({static_cast<MuscleGroup>(i), static_cast<double>(p.on[i]),
                               static_cast<double>(wrap360(p.on[i] + p.width[i])), 1.0});
  }
  return pattern;
}

// Evaluates candidates with the search protocol, in parallel, within the budget; memoises
// values; combines everything in candidate order so nothing depends on the thread count.
class Evaluator {
 public:
  Evaluator(const CyclingModel& model, const DirectSearchOptions& options)
      : model_(model), options_(options) {}

  // Values in the order of `points`; NaN for those left out (budget spent or cancelled).
  std::vector<double> evaluate(const std::vector<Point>& points) {
    std::vector<double> values(points.size(), kNotEvaluated);
    std::vector<Point> pending;
    for (const Point& p : points) {
      if (cache_.contains(p) || std::find(pending.begin(), pending.end(), p) != pending.end()) {
        continue;
      }
      if (evaluations_ + static_cast<int>(pending.size()) >= options_.max_evaluations) break;
      pending.push_back(p);
    }
    // chunks of a fixed size: progress reports and cancellation between chunks
    const int chunk = std::max(8, options_.threads);
    for (std::size_t begin = 0; begin < pending.size() && !cancelled();) {
      const int count = static_cast<int>(std::min<std::size_t>(chunk, pending.size() - begin));
      std::vector<double> chunk_values(count, kNotEvaluated);
      runParallel(count, options_.threads, [&](int i) {
        if (cancelled()) return;
        const Pattern pattern = toPattern(pending[begin + i], options_.muscles);
        chunk_values[i] = evaluatePattern(model_, pattern, options_.search_protocol).mean_rpm;
      });
      for (int i = 0; i < count; ++i) {
        if (std::isnan(chunk_values[i])) continue;
        const Point& p = pending[begin + i];
        cache_.emplace(p, chunk_values[i]);
        ++evaluations_;
        if (!has_best_ || chunk_values[i] > best_value_) {
          has_best_ = true;
          best_value_ = chunk_values[i];
          best_ = p;
        }
      }
      begin += count;
      if (options_.progress) options_.progress(evaluations_, best_value_);
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      const auto it = cache_.find(points[i]);
      if (it != cache_.end()) values[i] = it->second;
    }
    return values;
  }

  bool cancelled() const { return options_.cancel != nullptr && options_.cancel->load(); }
  bool stopped() const { return cancelled() || evaluations_ >= options_.max_evaluations; }
  int evaluations() const { return evaluations_; }
  bool hasBest() const { return has_best_; }
  const Point& best() const { return best_; }
  double bestValue() const { return best_value_; }

 private:
  const CyclingModel& model_;
  const DirectSearchOptions& options_;
  std::map<Point, double> cache_;
  int evaluations_ = 0;
  bool has_best_ = false;
  double best_value_ = -std::numeric_limits<double>::infinity();
  Point best_{};
};

// Generator of the N-point rank-1 lattice {(k/N, k g/N mod 1)} on the unit torus with the
// largest minimum distance between points (smallest g on ties): even coverage for any N.
int latticeGenerator(int n) {
  int best_g = 1;
  double best_distance = -1.0;
  for (int g = 1; g < std::max(2, n); ++g) {
    double min_distance = 2.0;
    for (int k = 1; k < n; ++k) {
      double dx = static_cast<double>(k) / n;
      double dy = static_cast<double>((static_cast<long long>(k) * g) % n) / n;
      dx = std::min(dx, 1.0 - dx);
      dy = std::min(dy, 1.0 - dy);
      min_distance = std::min(min_distance, std::hypot(dx, dy));
    }
    if (min_distance > best_distance + 1e-12) {
      best_distance = min_distance;
      best_g = g;
    }
  }
  return best_g;
}

class Search {
 public:
  Search(const CyclingModel& model, const DirectSearchOptions& options)
      : model_(model), options_(options), evaluator_(model, options) {
    if (options.muscles != 2 && options.muscles != 3) {
      throw std::invalid_argument("direct search: muscles must be 2 or 3");
    }
    if (!(options.min_width_deg > 0.0) || !(options.max_width_deg < 360.0) ||
        std::ceil(options.min_width_deg) > std::floor(options.max_width_deg)) {
      throw std::invalid_argument(
          "direct search: need 0 < min_width_deg <= max_width_deg < 360 (a whole degree "
          "between them)");
    }
    // whole-degree widths inside the allowed range
    min_width_ = static_cast<int>(std::ceil(options.min_width_deg));
    max_width_ = static_cast<int>(std::floor(options.max_width_deg));
    mid_width_ = (min_width_ + max_width_) / 2;
    std::mt19937_64 rng(options.seed);
    for (int& s : shift_) s = static_cast<int>(rng() % 360);
  }

  Point run() {
    const std::vector<Point> lattice = coarseLattice();
    const std::vector<double> values = evaluator_.evaluate(lattice);
    localStages(lattice, values);
    return finalChoice(lattice.front());
  }

  PatternScore finalScore() const { return final_score_; }
  int evaluations() const { return evaluator_.evaluations(); }

 private:
  int muscles() const { return options_.muscles; }

  // Every searched muscle has a window (stage-1 points of a three-muscle search do not).
  bool complete(const Point& p) const {
    return std::all_of(p.width.begin(), p.width.begin() + muscles(), [](int w) { return w > 0; });
  }

  // every searched muscle without a window, to be given its ON angle and width
  Point unstimulated() const {
    return {std::vector<int>(static_cast<std::size_t>(muscles()), 0),
            std::vector<int>(static_cast<std::size_t>(muscles()), 0)};
  }

  // Stage 1: quadriceps and hamstrings window centres on a shifted rank-1 lattice, middle
  // widths; the gluteus maximus (three muscles) is left out until stage 2.
  std::vector<Point> coarseLattice() {
    const int n =
        std::max(1, static_cast<int>(std::lround(kStage1Share * options_.max_evaluations)));
    const int g = latticeGenerator(n);
    spacing_deg_ = 360.0 / std::sqrt(static_cast<double>(n));
    std::vector<Point> points;
    for (int k = 0; k < n; ++k) {
      const double u = static_cast<double>(k) / n;
      const double v = static_cast<double>((static_cast<long long>(k) * g) % n) / n;
      const std::array<int, 2> centre{static_cast<int>(std::lround(360.0 * u)) + shift_[0],
                                      static_cast<int>(std::lround(360.0 * v)) + shift_[1]};
      Point p = unstimulated();
      for (int i = 0; i < 2; ++i) {
        p.on[i] = wrap360(centre[i] - mid_width_ / 2);
        p.width[i] = mid_width_;
      }
      points.push_back(p);
    }
    return points;
  }

  static int centreOf(const Point& p, int i) { return wrap360(p.on[i] + p.width[i] / 2); }

  // Quadriceps and hamstrings centres at least `separation` deg from every anchor.
  static bool distinctFrom(const Point& p, const std::vector<Point>& anchors, int separation) {
    return std::all_of(anchors.begin(), anchors.end(), [&](const Point& a) {
      return std::max(circularDistance(centreOf(a, 0), centreOf(p, 0)),
                      circularDistance(centreOf(a, 1), centreOf(p, 1))) >= separation;
    });
  }

  // Stages 2 and 3 from the best lattice point, then from the next best ones at least two
  // lattice spacings (centres) from every earlier start and optimum that reach half the
  // best lattice value; with budget left, a second pass at one spacing and any positive
  // value.
  void localStages(const std::vector<Point>& lattice, const std::vector<double>& values) {
    std::vector<int> order;
    for (int k = 0; k < static_cast<int>(lattice.size()); ++k) {
      if (!std::isnan(values[k])) order.push_back(k);
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return values[a] > values[b]; });
    if (order.empty()) return;
    const double top = values[order.front()];
    std::vector<Point> anchors;
    std::vector<bool> started(lattice.size(), false);
    for (int pass = 0; pass < 2; ++pass) {
      const int separation = static_cast<int>(std::lround((2 - pass) * spacing_deg_));
      for (const int k : order) {
        if (evaluator_.stopped()) return;
        if (started[k]) continue;
        if (!anchors.empty() && (values[k] <= 0.0 || (pass == 0 && values[k] < 0.5 * top))) {
          break;
        }
        if (!distinctFrom(lattice[k], anchors, separation)) continue;
        started[k] = true;
        anchors.push_back(lattice[k]);
        Point x = lattice[k];
        double value = values[k];
        if (muscles() == 3) gluteSweep(x, value);
        compassSearch(x, value);
        anchors.push_back(x);
        optima_.push_back({x, value});
      }
    }
  }

  // Stage 2 (three muscles): the gluteus maximus centre every 30 deg (seeded offset),
  // middle width, on top of the quadriceps and hamstrings windows of `x`.
  void gluteSweep(Point& x, double& value) {
    std::vector<Point> sweep;
    for (int j = 0; j < kGluteSweep; ++j) {
      Point p = x;
      p.on[2] = wrap360(shift_[2] + j * 360 / kGluteSweep - mid_width_ / 2);
      p.width[2] = mid_width_;
      sweep.push_back(p);
    }
    const std::vector<double> v = evaluator_.evaluate(sweep);
    bool found = false;
    for (std::size_t j = 0; j < sweep.size(); ++j) {
      if (!std::isnan(v[j]) && (!found || v[j] > value)) {
        found = true;
        x = sweep[j];
        value = v[j];
      }
    }
  }

  // Stage 3: best-of-poll compass search (compass_search.h) on every window's ON and OFF
  // edge and a rotation of the whole pattern, with extrapolation after a success; the step
  // halves after a poll without improvement, from a power of two near half the lattice
  // spacing down to kMinStep.
  void compassSearch(Point& x, double& value) {
    int step = kMinStep;
    while (2 * step <= std::max(kMinStep, static_cast<int>(0.5 * spacing_deg_))) step *= 2;
    CompassOptions compass;
    compass.first_step_deg = std::min(step, 32);
    compass.last_step_deg = kMinStep;
    compass.min_improvement = kImprovement;
    compass.poll.min_width_deg = min_width_;
    compass.poll.max_width_deg = max_width_;
    compass.poll.extrapolate = true;
    compass.poll.order = PollOrder::kLaterFirstEdgeByEdge;
    const CompassResult r = fes::compassSearch(
        x, value, [&](const std::vector<Point>& poll) { return evaluator_.evaluate(poll); },
        [&] { return evaluator_.stopped(); }, compass);
    x = r.best;
    value = r.value;
  }

  // The best kFinalCandidates distinct search-protocol optima (with the best point seen,
  // which differs from them only after a cancellation) scored with the final protocol;
  // the highest final mean cadence wins, the better search value on ties.
  Point finalChoice(const Point& fallback) {
    std::vector<std::pair<Point, double>> candidates = optima_;
    if (evaluator_.hasBest() && complete(evaluator_.best())) {
      candidates.push_back({evaluator_.best(), evaluator_.bestValue()});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    // a cancelled search scores only its best so far, to return promptly
    const int wanted = evaluator_.cancelled() ? 1 : kFinalCandidates;
    std::vector<Point> distinct;
    for (const auto& c : candidates) {
      if (static_cast<int>(distinct.size()) == wanted) break;
      if (std::find(distinct.begin(), distinct.end(), c.first) == distinct.end()) {
        distinct.push_back(c.first);
      }
    }
    if (distinct.empty()) {
      // cancelled before any complete candidate: the best so far with the gluteus
      // maximus (three muscles) at its first sweep position
      Point p = evaluator_.hasBest() ? evaluator_.best() : fallback;
      if (!complete(p)) {
        p.on[2] = wrap360(shift_[2] - mid_width_ / 2);
        p.width[2] = mid_width_;
      }
      distinct.push_back(p);
    }
    std::vector<PatternScore> scores(distinct.size());
    runParallel(static_cast<int>(distinct.size()), options_.threads, [&](int i) {
      scores[i] =
          evaluatePattern(model_, toPattern(distinct[i], muscles()), options_.final_protocol);
    });
    std::size_t best = 0;
    for (std::size_t i = 1; i < scores.size(); ++i) {
      if (scores[i].mean_rpm > scores[best].mean_rpm) best = i;
    }
    final_score_ = scores[best];
    return distinct[best];
  }

  const CyclingModel& model_;
  const DirectSearchOptions& options_;
  Evaluator evaluator_;
  int min_width_ = 0, max_width_ = 0, mid_width_ = 0;
  std::array<int, kMaxMuscles> shift_{};
  double spacing_deg_ = 360.0;
  std::vector<std::pair<Point, double>> optima_;
  PatternScore final_score_;
};

}  // namespace

DirectSearchResult directSearchPattern(const CyclingModel& model,
                                       const DirectSearchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  DirectSearchOptions o = options;
  o.threads = std::max(1, o.threads);
  o.max_evaluations = std::max(0, o.max_evaluations);
  Search search(model, o);
  const Point best = search.run();
  DirectSearchResult result;
  result.pattern = toPattern(best, o.muscles);
  result.score = search.finalScore();
  result.evaluations = search.evaluations();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace fes
