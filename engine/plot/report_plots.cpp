#include "plot/report_plots.h"

namespace fes::plot {

std::string learningCurveSvg(const std::vector<double>& episode_returns,
                             const std::vector<int>& test_episodes,
                             const std::vector<double>& test_returns,
                             const LearningCurveOptions& options) {
  LineChart chart;
  chart.title = options.title;
  chart.x = {"Episode", "", {}, {}, true};
  chart.y = {"Return (sum of rewards per episode)", "", {}, {}, false};
  Series training;
  training.name = "training episode";
  training.colour = "#56B4E9";  // sky blue: the noisy background
  training.stroke_width = 1.5;
  for (size_t i = 0; i < episode_returns.size(); ++i) {
    training.x.push_back(static_cast<double>(i + 1));
    training.y.push_back(episode_returns[i]);
  }
  Series tests;
  tests.name = "deterministic test";
  tests.colour = "#0072B2";  // blue, darker and with dots: what the stop rule watches
  tests.stroke_width = 2.5;
  tests.markers = true;
  for (const int e : test_episodes) tests.x.push_back(static_cast<double>(e));
  tests.y = test_returns;
  chart.series = {training, tests};
  if (options.plateau_episode > 0) {
    chart.reference_lines.push_back(
        {true, static_cast<double>(options.plateau_episode), "plateau", "#D55E00"});
  }
  if (options.selected_episode > 0) {
    chart.reference_lines.push_back(
        {true, static_cast<double>(options.selected_episode), "kept policy", "#009E73"});
  }
  return renderSvg(chart);
}

std::string cadenceTracesSvg(const std::vector<CadenceTrace>& traces,
                             const CadenceChartOptions& options) {
  LineChart chart;
  chart.title = options.title;
  chart.x = {"Time", "s", {}, {}, true};
  chart.y = {"Cadence", "RPM", {}, {}, true};
  for (const CadenceTrace& t : traces) {
    Series s;
    s.name = t.name;
    s.x = t.times_s;
    s.y = t.cadence_rpm;
    chart.series.push_back(std::move(s));
  }
  chart.regions = options.regions;
  if (options.target_rpm) {
    chart.reference_lines.push_back({false, *options.target_rpm,
                                     "target " + formatNumber(*options.target_rpm, 1) + " RPM",
                                     ""});
  }
  return renderSvg(chart);
}

DialPattern dialPatternWithPolicy(const std::string& label, const Pattern& pattern,
                                  const rl::PolicyCurve& curve) {
  DialPattern d{label, pattern, {}};
  for (size_t m = 0; m < d.policy_curve.size() && m < curve.intensity.size(); ++m) {
    d.policy_curve[m] = curve.intensity[m];
  }
  return d;
}

}  // namespace fes::plot
