// BM_InsertTransitions4000: one insertTransitions call of the paper's fine-tuning data
// set (ten 10-s sessions, 50 ms steps, two legs = 4,000 transitions; 3 muscles, state dim
// 6) into a WAL database on disk: one prepared statement, one transaction, one fsync at
// commit (synchronous = FULL). The session row each batch belongs to is created outside
// the timed region. BM_LoadTransitions4000 reads them all back.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "store/store.h"

namespace {

namespace fs = std::filesystem;

std::vector<fes::rl::LegTransition> transitions4000() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> value(-1.0f, 1.0f);
  std::vector<fes::rl::LegTransition> transitions(4000);
  for (fes::rl::LegTransition& t : transitions) {
    for (float& v : t.state.values) v = value(rng);
    for (float& v : t.next_state.values) v = value(rng);
    for (float& v : t.action) v = 0.5f * (value(rng) + 1.0f);
    t.reward = value(rng);
  }
  return transitions;
}

// A fresh database in a temporary folder, removed when the benchmark ends.
struct BenchDatabase {
  explicit BenchDatabase(const std::string& name)
      : dir(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    fes::Result<fes::store::Store> opened = fes::store::Store::open((dir / "bench.db").string());
    if (!opened) {
      std::fprintf(stderr, "%s\n", opened.error().c_str());
      std::abort();
    }
    store.emplace(std::move(opened).value());
    fes::Pattern pattern;
    pattern.name = "bench";
    pattern.muscles = {{fes::MuscleGroup::quadriceps, 300.0, 40.0, 1.0}};
    record.pattern_id =
        store->insertPattern({pattern, fes::store::PatternOrigin::manual, {}}).value();
    record.rider_id = store->insertRider({"virtual", 1, ""}).value();
    recording.session = "bench";
  }
  ~BenchDatabase() {
    store.reset();
    fs::remove_all(dir);
  }
  fes::store::RowId newSession() { return store->insertSession(record, recording).value(); }

  fs::path dir;
  std::optional<fes::store::Store> store;
  fes::store::SessionRecord record;
  fes::session::Recording recording;
};

void BM_InsertTransitions4000(benchmark::State& bench) {
  BenchDatabase db("fes_bench_store_insert");
  const std::vector<fes::rl::LegTransition> transitions = transitions4000();
  for (auto _ : bench) {
    bench.PauseTiming();
    const fes::store::RowId session = db.newSession();
    bench.ResumeTiming();
    const fes::Result<int> rows = db.store->insertTransitions(session, transitions, 6, 3);
    if (!rows) bench.SkipWithError(rows.error().c_str());
    benchmark::DoNotOptimize(rows.ok());
  }
  bench.counters["rows_per_s"] = benchmark::Counter(
      4000.0 * static_cast<double>(bench.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_InsertTransitions4000)->Unit(benchmark::kMillisecond);

void BM_LoadTransitions4000(benchmark::State& bench) {
  BenchDatabase db("fes_bench_store_load");
  const fes::store::RowId session = db.newSession();
  if (!db.store->insertTransitions(session, transitions4000(), 6, 3).ok()) {
    bench.SkipWithError("insert failed");
  }
  for (auto _ : bench) {
    const auto rows = db.store->transitions(session);
    benchmark::DoNotOptimize(rows.ok());
  }
}
BENCHMARK(BM_LoadTransitions4000)->Unit(benchmark::kMillisecond);

}  // namespace
