// BM_CqlUpdate/n: one full CQL update (SAC's update plus the conservative term on 3N
// sampled actions per state, CqlConfig defaults) on a batch of 256 drawn from 4,000
// random transitions, n stimulated muscles (state dim 3 + n), 2 x 64 ReLU, single
// thread: the shapes of BM_SacUpdate. BM_FineTune4000: fineTuneOffline with its default
// number of steps on 4,000 random transitions from a fresh model-based agent (issue
// budget: <= 5 s on the 2-core machine; paper: ~1 min).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "rl/cql.h"
#include "rl/offline_finetune.h"
#include "rl/rng.h"

namespace {

std::vector<fes::rl::LegTransition> randomTransitions(int count, int muscles,
                                                      std::mt19937_64& rng) {
  std::vector<fes::rl::LegTransition> out(count);
  for (fes::rl::LegTransition& t : out) {
    fes::rl::fillStandardNormal(t.state.values.data(), 3 + muscles, rng);
    fes::rl::fillStandardNormal(t.next_state.values.data(), 3 + muscles, rng);
    for (int i = 0; i < muscles; ++i) t.action[i] = static_cast<float>(fes::rl::uniform01(rng));
    t.reward = static_cast<float>(fes::rl::standardNormal(rng));
  }
  return out;
}

fes::rl::SacConfig sacConfig(int muscles) {
  fes::rl::SacConfig config;
  config.state_dim = 3 + muscles;
  config.action_dim = muscles;
  config.batch_size = 256;
  return config;
}

void runCqlUpdates(benchmark::State& bench, int n, const fes::rl::CqlConfig& cql) {
  const fes::rl::SacConfig config = sacConfig(n);
  fes::rl::CqlAgent agent(config, cql);
  fes::rl::ReplayBuffer buffer(4000, config.state_dim, n);
  std::mt19937_64 rng(0);
  for (const fes::rl::LegTransition& t : randomTransitions(4000, n, rng)) {
    buffer.add(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(), false);
  }
  for (int k = 0; k < 50; ++k) agent.update(buffer, rng);  // warm-up, as BM_SacUpdate
  for (auto _ : bench) {
    const fes::rl::UpdateStats stats = agent.update(buffer, rng);
    benchmark::DoNotOptimize(stats.critic_loss);
  }
  bench.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
}

// the default CqlConfig (N = 1)
void BM_CqlUpdate(benchmark::State& bench) {
  runCqlUpdates(bench, static_cast<int>(bench.range(0)), fes::rl::CqlConfig{});
}
BENCHMARK(BM_CqlUpdate)->Arg(2)->Arg(3)->Unit(benchmark::kMicrosecond);

// BM_CqlUpdateSamples/n/N: the cost of N samples per source (the trade-off in CQL.md)
void BM_CqlUpdateSamples(benchmark::State& bench) {
  fes::rl::CqlConfig cql;
  cql.samples = static_cast<int>(bench.range(1));
  runCqlUpdates(bench, static_cast<int>(bench.range(0)), cql);
}
BENCHMARK(BM_CqlUpdateSamples)
    ->Args({2, 2})
    ->Args({2, 4})
    ->Args({2, 10})
    ->Unit(benchmark::kMicrosecond);

void BM_FineTune4000(benchmark::State& bench) {
  const int n = 2;
  std::mt19937_64 rng(1);
  const std::vector<fes::rl::LegTransition> data = randomTransitions(4000, n, rng);
  const std::string model_based = fes::rl::SacAgent(sacConfig(n)).serialize();
  const fes::rl::OfflineFineTuneOptions options;  // the defaults, steps included
  for (auto _ : bench) {
    auto result = fes::rl::fineTuneOffline(model_based, data, 3 + n, n, options);
    if (!result) {
      bench.SkipWithError(result.error().c_str());
      break;
    }
    benchmark::DoNotOptimize(result->agent.data());
  }
  bench.counters["steps"] = options.gradient_steps;
}
BENCHMARK(BM_FineTune4000)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
