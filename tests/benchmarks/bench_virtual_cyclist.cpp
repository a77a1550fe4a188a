// BM_VirtualCyclist10s: 10 s of the typical virtual cyclist riding the default pattern
// through the safety layer at 25 ms updates, against BM_SimulatePattern10s, the same 10 s
// of the measured model alone. The cyclist's own work (sensor, delay, fatigue, one model
// step per physics step) should add little.
#include <benchmark/benchmark.h>

#include <numbers>

#include "safety/safety_layer.h"
#include "sim/simulate.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace {

fes::Pattern benchPattern() {
  fes::Pattern p;
  p.name = "bench";
  p.muscles = {{fes::MuscleGroup::quadriceps, 300.0, 80.0, 1.0},
               {fes::MuscleGroup::hamstrings, 75.0, 205.0, 1.0}};
  return p;
}

void BM_SimulatePattern10s(benchmark::State& bench) {
  const auto model = fes::CyclingModel::build(fes::Setup{});
  const fes::Pattern pattern = benchPattern();
  for (auto _ : bench) {
    benchmark::DoNotOptimize(fes::simulatePattern(model.value(), pattern, {}).mean_rpm);
  }
}
BENCHMARK(BM_SimulatePattern10s)->Unit(benchmark::kMillisecond);

void BM_VirtualCyclist10s(benchmark::State& bench) {
  auto rider = fes::devices::VirtualCyclist::create(fes::Setup{}, fes::devices::typicalRider());
  auto layer = fes::devices::SafetyLayer::create(
      rider.value()->device(), *rider.value(), *rider.value(),
      fes::devices::limitsFromSettings({}, "default settings").value());
  fes::devices::VirtualCyclist& vc = *rider.value();
  const fes::Pattern pattern = benchPattern();
  for (auto _ : bench) {
    vc.startSession(0.0);
    layer.value()->reset();
    for (int k = 0; k < 400; ++k) {
      std::array<double, fes::kMuscleGroupCount> right{}, left{};
      if (const auto r = vc.latest()) {
        const double theta = r->crank_angle_deg * std::numbers::pi / 180.0;
        for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
          right[g] = pattern.rightIntensity(static_cast<fes::MuscleGroup>(g), theta);
          left[g] = pattern.leftIntensity(static_cast<fes::MuscleGroup>(g), theta);
        }
      }
      layer.value()->send(fes::session::commandFor({}, right, left));
      vc.waitUntil((k + 1) * 0.025);
    }
    benchmark::DoNotOptimize(vc.trueCadenceRpm());
  }
}
BENCHMARK(BM_VirtualCyclist10s)->Unit(benchmark::kMillisecond);

}  // namespace
