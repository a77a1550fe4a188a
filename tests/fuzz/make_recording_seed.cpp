// Writes the seed database of fuzz_session_recording (corpus/session_recording/): a small
// project with a setup, a rider, a run, a pattern, two sessions (one stopped by the safety
// layer) and a note, through the Store API. Not part of the suite; rebuild the seed with
//   cmake --build <build> --target fuzz_make_recording_seed
//   <build>/tests/fuzz/fuzz_make_recording_seed OUT.db
// then shrink it (sqlite3 OUT.db 'PRAGMA journal_mode=DELETE; PRAGMA page_size=512; VACUUM;').
#include <cstdio>
#include <string>

#include "pattern/pattern.h"
#include "session/recording.h"
#include "setup/setup.h"
#include "store/store.h"

namespace {

fes::session::Recording recording(const fes::Pattern& pattern, int samples, bool stopped) {
  fes::session::Recording r;
  r.session = stopped ? "session 2: rotate +10 deg" : "session 1: the pattern itself";
  r.pattern = pattern;
  r.sample_period_s = 0.025;
  for (int i = 0; i < samples; ++i) {
    fes::session::RecordingSample s;
    s.time_s = 0.025 * i;
    s.crank_angle_deg = static_cast<double>((40 + 9 * i) % 360);
    s.cadence_rpm = 30.0 + 0.5 * i;
    s.stimulation_right = {i % 4 == 0 ? 0.0 : 0.8, 0.0, 0.25};
    s.stimulation_left = {0.0, i % 3 == 0 ? 1.0 : 0.0, 0.0};
    s.assisted = i < 3;
    s.start_up = i < 5;
    r.samples.push_back(s);
  }
  r.stopped_by_safety = stopped;
  if (stopped) r.stop_reason = "stale crank data";
  return r;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return fail("usage: fuzz_make_recording_seed OUT.db");
  auto opened = fes::store::Store::open(argv[1]);
  if (!opened) return fail(opened.error());
  fes::store::Store db = std::move(opened).value();
  if (auto r = db.insertProjectInfo("Ann"); !r) return fail(r.error());
  const auto setup = db.insertSetup(fes::Setup{});
  if (!setup) return fail(setup.error());
  const auto rider = db.insertRider({"virtual cyclist", 42, "default"});
  if (!rider) return fail(rider.error());
  fes::store::PipelineRunRecord run;
  run.label = "fuzz seed";
  run.seed = 7;
  run.setup_id = setup.value();
  run.rider_id = rider.value();
  const auto run_id = db.insertPipelineRun(run);
  if (!run_id) return fail(run_id.error());
  fes::Pattern pattern;
  pattern.name = "seed";
  pattern.muscles = {{fes::MuscleGroup::quadriceps, 300.0, 80.0, 1.0, 0.0},
                     {fes::MuscleGroup::hamstrings, 75.0, 205.0, 0.7, 0.0}};
  const auto pattern_id = db.insertPattern({pattern, fes::store::PatternOrigin::model_based, {}});
  if (!pattern_id) return fail(pattern_id.error());
  for (int ordinal = 1; ordinal <= 2; ++ordinal) {
    fes::store::SessionRecord record;
    record.pipeline_run_id = run_id.value();
    record.ordinal = ordinal;
    record.pattern_id = pattern_id.value();
    record.rider_id = rider.value();
    record.planned_s = 10.0;
    record.start_crank_deg = 40.0;
    record.mean_rpm = 35.0;
    record.sd_rpm = 2.5;
    const auto id =
        db.insertSession(record, recording(pattern, ordinal == 1 ? 12 : 7, ordinal == 2));
    if (!id) return fail(id.error());
    if (ordinal == 2) {
      if (auto n = db.insertNote({"therapist", "stopped: sensor cable", pattern_id.value(),
                                  run_id.value(), id.value()});
          !n) {
        return fail(n.error());
      }
    }
  }
  return 0;
}
