// BM_Train: the whole default model-based training (`fescycle train` on the default
// setup, 2 muscles, seed 1: every learner, test and selection ride), the default two
// threads. One iteration takes seconds; the counters report what the run did.
#include <benchmark/benchmark.h>

#include "model/cycling_model.h"
#include "rl/trainer.h"

namespace {

void BM_Train(benchmark::State& bench) {
  const fes::CyclingModel model = fes::CyclingModel::build(fes::Setup{}).value();
  fes::rl::TrainingOptions options;
  fes::rl::TrainingResult result;
  for (auto _ : bench) {
    result = fes::rl::trainModelBasedPattern(model, options);
    // on a copy: benchmark 1.7's DoNotOptimize(double&) left a stack address in the
    // result's mean_rpm (the counter read 6.95e-310 instead of the kept pattern's RPM)
    double rpm = result.selected_score.mean_rpm;
    benchmark::DoNotOptimize(rpm);
  }
  bench.counters["episodes"] = result.episodes;
  bench.counters["learners"] = static_cast<double>(result.learners.size());
  bench.counters["mean_rpm"] = result.selected_score.mean_rpm;
  bench.counters["update_s"] = result.update_s;
  bench.counters["simulation_s"] = result.simulation_s;
}
BENCHMARK(BM_Train)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
