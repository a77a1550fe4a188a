#pragma once
// The report's plots as SVG, from the pipeline's own data: the learning curve of the SAC
// training, cadence traces of ridden sessions, and pattern dials (pattern_dial.h).
#include <optional>
#include <string>
#include <vector>

#include "plot/line_chart.h"
#include "plot/pattern_dial.h"
#include "rl/pattern_extraction.h"

namespace fes::plot {

struct LearningCurveOptions {
  std::string title = "Learning curve (SAC)";
  int plateau_episode = 0;   // > 0: a reference line "plateau"
  int selected_episode = 0;  // > 0: a reference line "kept policy"
};

// episode_returns[i] is episode i + 1 (1-based, as test_episodes counts); test_returns[j]
// was measured after episode test_episodes[j].
std::string learningCurveSvg(const std::vector<double>& episode_returns,
                             const std::vector<int>& test_episodes,
                             const std::vector<double>& test_returns,
                             const LearningCurveOptions& options = {});

struct CadenceTrace {
  std::string name;  // legend text: "model-based", "session 3 (rotated +10°)"
  std::vector<double> times_s;
  std::vector<double> cadence_rpm;
};

struct CadenceChartOptions {
  std::string title = "Cadence";
  std::vector<Region> regions;       // e.g. discarded warm-up or assisted periods (s)
  std::optional<double> target_rpm;  // a dashed horizontal line
};

std::string cadenceTracesSvg(const std::vector<CadenceTrace>& traces,
                             const CadenceChartOptions& options = {});

// A dial entry with the learned policy curve as its intensity band (rl::PolicyCurve keeps
// one curve per muscle index = MuscleGroup order; empty curves are left out).
DialPattern dialPatternWithPolicy(const std::string& label, const Pattern& pattern,
                                  const rl::PolicyCurve& curve);

}  // namespace fes::plot
