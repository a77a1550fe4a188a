// The compass search over whole-degree window edges (engine/search/compass_search.h) on
// objectives whose whole-degree maximum is known by hand: a peak at given ON and OFF edges
// (minus the squared circular distances, so separable and concave in each edge), with and
// without wrap-around at 0/360, width limits, same widths, extrapolation, unscored (NaN)
// candidates and a stop predicate.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "search/compass_search.h"

namespace fes {
// gtest prints a failed EdgePoint comparison as "ON/width ..."
void PrintTo(const EdgePoint& p, std::ostream* os) {
  for (size_t i = 0; i < p.on.size(); ++i) *os << p.on[i] << "/" << p.width[i] << " ";
}
}  // namespace fes

namespace {

using fes::CompassOptions;
using fes::CompassResult;
using fes::EdgePoint;
using fes::PollOrder;
using fes::wrap360;

int circularGap(int a, int b) {
  const int d = wrap360(a - b);
  return std::min(d, 360 - d);
}

// Best (0) with ON edges at `on` and OFF edges at `off`; each degree away costs its square.
struct EdgePeak {
  std::vector<int> on, off;
  double operator()(const EdgePoint& p) const {
    double v = 0.0;
    for (size_t i = 0; i < p.on.size(); ++i) {
      const int a = circularGap(p.on[i], on[i]);
      const int b = circularGap(wrap360(p.on[i] + p.width[i]), off[i]);
      v -= a * a + b * b;
    }
    return v;
  }
};

// A batch objective that records every batch it is given.
struct Recorder {
  explicit Recorder(std::function<double(const EdgePoint&)> f) : value(std::move(f)) {}
  std::function<double(const EdgePoint&)> value;
  std::vector<std::vector<EdgePoint>> batches;
  std::vector<double> operator()(const std::vector<EdgePoint>& batch) {
    batches.push_back(batch);
    std::vector<double> v;
    for (const EdgePoint& p : batch) v.push_back(value(p));
    return v;
  }
  fes::BatchObjective objective() {
    return [this](const std::vector<EdgePoint>& b) { return (*this)(b); };
  }
  std::vector<EdgePoint> all() const {
    std::vector<EdgePoint> out;
    for (const auto& b : batches) out.insert(out.end(), b.begin(), b.end());
    return out;
  }
};

CompassOptions toTheDegree() {
  CompassOptions o;
  o.first_step_deg = 16;
  o.last_step_deg = 1;  // a poll at 1 deg without improvement: every edge at its best
  o.poll.min_width_deg = 40;
  o.poll.max_width_deg = 220;
  return o;
}

EdgePoint point(std::vector<int> on, std::vector<int> width) {
  return {std::move(on), std::move(width)};
}

TEST(CompassSearch, WrapsAnglesToWholeDegreesInZeroTo360) {
  EXPECT_EQ(wrap360(0), 0);
  EXPECT_EQ(wrap360(360), 0);
  EXPECT_EQ(wrap360(-1), 359);
  EXPECT_EQ(wrap360(725), 5);
  EXPECT_EQ(wrap360(-725), 355);
}

// Two windows (ON 63 -> OFF 171, ON 200 -> OFF 290) from 130-deg windows elsewhere: found to
// the degree, in both poll orders, with and without extrapolation.
TEST(CompassSearch, FindsTheWholeDegreePeakOfAConcaveObjective) {
  const EdgePeak peak{{63, 200}, {171, 290}};
  const EdgePoint start = point({20, 250}, {130, 130});
  for (const PollOrder order :
       {PollOrder::kLaterFirstEdgeByEdge, PollOrder::kEarlierFirstBothEdges}) {
    for (const bool extrapolate : {false, true}) {
      CompassOptions o = toTheDegree();
      o.poll.order = order;
      o.poll.extrapolate = extrapolate;
      Recorder rec{peak};
      const CompassResult r = fes::compassSearch(start, peak(start), rec.objective(), {}, o);
      EXPECT_EQ(r.best, point({63, 200}, {108, 90})) << "extrapolate " << extrapolate;
      EXPECT_DOUBLE_EQ(r.value, 0.0);
      EXPECT_EQ(r.polls, static_cast<int>(rec.batches.size()));
    }
  }
}

// ON 30 -> OFF 90 to a peak at ON 350 -> OFF 40: the ON edge moves earlier across 0 deg.
TEST(CompassSearch, CrossesZeroDegreesToAPeakThatWrapsAround) {
  const EdgePeak peak{{350}, {40}};
  const EdgePoint start = point({30}, {60});
  Recorder rec{peak};
  const CompassResult r =
      fes::compassSearch(start, peak(start), rec.objective(), {}, toTheDegree());
  EXPECT_EQ(r.best, point({350}, {50}));
  EXPECT_DOUBLE_EQ(r.value, 0.0);
  for (const EdgePoint& p : rec.all()) {
    EXPECT_GE(p.on[0], 0);
    EXPECT_LT(p.on[0], 360);
  }
}

// An objective that always prefers wider (or narrower) windows ends at the width limit and
// never asks for a candidate beyond it, the extrapolated ones included.
TEST(CompassSearch, KeepsEveryCandidateWithinTheWidthRange) {
  for (const int sign : {1, -1}) {
    CompassOptions o = toTheDegree();
    o.poll.min_width_deg = 50;
    o.poll.max_width_deg = 100;
    o.poll.extrapolate = true;
    const EdgePeak timing{{90, 250}, {160, 330}};
    Recorder rec{
        [&](const EdgePoint& p) { return timing(p) + 1000.0 * sign * (p.width[0] + p.width[1]); }};
    const EdgePoint start = point({90, 250}, {70, 80});
    const CompassResult r = fes::compassSearch(start, rec.value(start), rec.objective(), {}, o);
    const int limit = sign > 0 ? 100 : 50;
    EXPECT_EQ(r.best.width, (std::vector<int>{limit, limit}));
    for (const EdgePoint& p : rec.all()) {
      for (const int w : p.width) {
        EXPECT_GE(w, 50);
        EXPECT_LE(w, 100);
      }
    }
  }
}

// Same widths: windows 100 and 60 deg wide only move; window 1 is best half-way between its
// ON edge's best (100) and its OFF edge's best (240) less its width: ON 120 (-800), window 2
// at its peak ON 300 (OFF 0).
TEST(CompassSearch, SameWidthsOnlyMovesWholeWindows) {
  const EdgePeak peak{{100, 300}, {240, 0}};
  const EdgePoint start = point({60, 330}, {100, 60});
  CompassOptions o = toTheDegree();
  o.poll.same_widths = true;
  for (const PollOrder order :
       {PollOrder::kLaterFirstEdgeByEdge, PollOrder::kEarlierFirstBothEdges}) {
    o.poll.order = order;
    Recorder rec{peak};
    const CompassResult r = fes::compassSearch(start, peak(start), rec.objective(), {}, o);
    EXPECT_EQ(r.best, point({120, 300}, {100, 60}));
    EXPECT_DOUBLE_EQ(r.value, -800.0);
    for (const EdgePoint& p : rec.all()) EXPECT_EQ(p.width, start.width);
  }
}

// The two poll orders, written out for ON 100 -> OFF 200 and a 4-deg step.
TEST(CompassSearch, PollsEveryEdgeAndTheWholePatternInTheCallersOrder) {
  const EdgePoint x = point({100}, {100});
  fes::PollOptions o;
  o.order = PollOrder::kLaterFirstEdgeByEdge;
  EXPECT_EQ(fes::compassPoll(x, 4, o),
            (std::vector<EdgePoint>{point({104}, {96}), point({96}, {104}), point({100}, {104}),
                                    point({100}, {96}), point({104}, {100}), point({96}, {100})}));
  o.order = PollOrder::kEarlierFirstBothEdges;
  EXPECT_EQ(fes::compassPoll(x, 4, o),
            (std::vector<EdgePoint>{point({96}, {104}), point({100}, {96}), point({104}, {96}),
                                    point({100}, {104}), point({96}, {100}), point({104}, {100})}));
  // one window moved as a whole is the whole pattern moved: asked once
  o.same_widths = true;
  EXPECT_EQ(fes::compassPoll(x, 4, o),
            (std::vector<EdgePoint>{point({96}, {100}), point({104}, {100})}));
  // at the widest allowed width the moves that widen are dropped
  o = {};
  o.max_width_deg = 100;
  EXPECT_EQ(fes::compassPoll(x, 4, o),
            (std::vector<EdgePoint>{point({104}, {96}), point({100}, {96}), point({104}, {100}),
                                    point({96}, {100})}));
  // extrapolation: twice the last move (ON 96 -> 100, width 104 -> 100) as the last point,
  // the ON angle the short way round and the width clamped to the range
  o = {};
  o.extrapolate = true;
  o.min_width_deg = 95;
  const EdgePoint previous = point({96}, {104});
  EXPECT_EQ(fes::compassPoll(x, 4, o, &previous).back(), point({108}, {95}));
  const EdgePoint across = point({358}, {100});  // 358 -> 4: a 6-deg move later
  EXPECT_EQ(fes::compassPoll(point({4}, {100}), 4, o, &across).back(), point({16}, {100}));
  o.extrapolate = false;
  EXPECT_EQ(fes::compassPoll(x, 4, o, &previous).size(), 6U);
}

// ON 100 -> OFF 200 to a peak at ON 110 -> OFF 210 (worked by hand): step 8 moves the
// pattern to ON 108, step 8 and 4 find nothing better (4 only ties), step 2 moves it to
// 110, steps 2 and 1 find nothing: 6 polls of 6 points, plus the extrapolated point in the
// poll after each move (ON 108 + 2 * 8 = 124, ON 110 + 2 * 2 = 114) and in no other.
TEST(CompassSearch, ExtrapolatesOnlyAfterASuccessfulPoll) {
  const EdgePeak peak{{110}, {210}};
  const EdgePoint start = point({100}, {100});
  for (const bool extrapolate : {false, true}) {
    CompassOptions o = toTheDegree();
    o.first_step_deg = 8;
    o.poll.extrapolate = extrapolate;
    Recorder rec{peak};
    const CompassResult r = fes::compassSearch(start, peak(start), rec.objective(), {}, o);
    EXPECT_EQ(r.best, point({110}, {100}));
    EXPECT_DOUBLE_EQ(r.value, 0.0);
    ASSERT_EQ(rec.batches.size(), 6U);
    const std::vector<size_t> sizes{6, extrapolate ? 7U : 6U, 6, 6, extrapolate ? 7U : 6U, 6};
    for (size_t k = 0; k < sizes.size(); ++k) EXPECT_EQ(rec.batches[k].size(), sizes[k]) << k;
    if (extrapolate) {
      EXPECT_EQ(rec.batches[1].back(), point({124}, {100}));
      EXPECT_EQ(rec.batches[4].back(), point({114}, {100}));
    }
  }
}

// Candidates with ON later than 104 deg are not scored (NaN): the search ends at the best
// scored point, ON 104 -> OFF 210 (-36), never at an unscored one.
TEST(CompassSearch, NeverTakesAnUnscoredCandidate) {
  const EdgePeak peak{{110}, {210}};
  int unscored = 0;
  Recorder rec{[&](const EdgePoint& p) {
    if (p.on[0] > 104 && p.on[0] < 200) {
      ++unscored;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return peak(p);
  }};
  const EdgePoint start = point({80}, {100});
  const CompassResult r =
      fes::compassSearch(start, peak(start), rec.objective(), {}, toTheDegree());
  EXPECT_EQ(r.best, point({104}, {106}));
  EXPECT_DOUBLE_EQ(r.value, -36.0);
  EXPECT_GT(unscored, 0);
}

// Nothing scored: every poll fails, so the step halves 16, 8, 4, 2 and the start stands.
TEST(CompassSearch, APollWithNothingScoredHalvesTheStep) {
  CompassOptions o = toTheDegree();
  o.last_step_deg = 2;
  Recorder rec{[](const EdgePoint&) { return std::numeric_limits<double>::quiet_NaN(); }};
  const EdgePoint start = point({100}, {100});
  const CompassResult r = fes::compassSearch(start, -5.0, rec.objective(), {}, o);
  EXPECT_EQ(r.best, start);
  EXPECT_DOUBLE_EQ(r.value, -5.0);
  EXPECT_EQ(r.polls, 4);
}

TEST(CompassSearch, StopsBeforeThePollTheStopPredicateRefuses) {
  const EdgePeak peak{{63, 200}, {171, 290}};
  const EdgePoint start = point({20, 250}, {130, 130});
  Recorder rec{peak};
  const auto afterThree = [&] { return rec.batches.size() >= 3; };
  const CompassResult r =
      fes::compassSearch(start, peak(start), rec.objective(), afterThree, toTheDegree());
  EXPECT_EQ(r.polls, 3);
  EXPECT_EQ(rec.batches.size(), 3U);
  EXPECT_GT(r.value, peak(start));  // the three polls moved it
  const CompassResult none = fes::compassSearch(
      start, peak(start), rec.objective(), [] { return true; }, toTheDegree());
  EXPECT_EQ(none.polls, 0);
  EXPECT_EQ(none.best, start);
  EXPECT_EQ(rec.batches.size(), 3U);
}

TEST(CompassSearch, RefusesAZeroLastStepAndAnObjectiveThatSkipsCandidates) {
  CompassOptions o = toTheDegree();
  o.last_step_deg = 0;
  const auto none = [](const std::vector<EdgePoint>&) { return std::vector<double>{}; };
  EXPECT_THROW(fes::compassSearch(point({0}, {90}), 0.0, none, {}, o), std::invalid_argument);
  EXPECT_THROW(fes::compassSearch(point({0}, {90}), 0.0, none, {}, toTheDegree()),
               std::invalid_argument);
}

}  // namespace
