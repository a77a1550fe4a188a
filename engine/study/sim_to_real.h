#pragma once
// The method's second phase over many riders (CQL.md, "Sim-to-real study"): per method
// seed, one model-based pattern trained on the model, then per rider the ten sessions,
// CQL fine-tuning and repeated 30-s evaluations of both patterns from evenly spaced
// start angles. A rider identical to the model ("model") is the control: a gain there is
// the fine-tuning correcting SAC's own pattern, not adapting to a rider. A win needs a
// gain larger than the spread of the repeated evaluations and no start angle the
// fine-tuned pattern stalls from where the model-based one starts (CQL.md, "Start
// failures and the start check"). The riders come through the
// engine's rig port, so the study runs on the virtual cyclist (app) or any other rig.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "model/cycling_model.h"
#include "pattern/pattern.h"
#include "pipeline/pipeline.h"
#include "session/rig_ports.h"
#include "study/rider_ceiling.h"

namespace fes::study {

// The repeat comparison and the start check's rule are the product's (pipeline/start_check.h):
// the study measures the method with the rules the product applies.
using pipeline::checkStartAngles;
using pipeline::compareRepeats;
using pipeline::cyclingMean;
using pipeline::kCyclingRpm;
using pipeline::startCheckDeliversFineTuned;
using RiderComparison = pipeline::RepeatComparison;

// Which question a rider answers in the report.
enum class RiderGroup {
  control,    // "model": identical to the model the pattern was trained on
  selection,  // seeds 1-10: the study's settings were chosen on them
  held_out,   // any other seed: never looked at while choosing settings
  profile,    // a named profile (typical, weak, ...)
};
const char* toString(RiderGroup group);
// The group of a rider spec ("model", "7", "typical:3"); the ":N" noise stream is ignored.
RiderGroup riderGroupOf(const std::string& spec);

// `repeats` start angles evenly spaced over the revolution from 0 deg (3: 0, 120, 240).
std::vector<double> evaluationStartAngles(int repeats);

// SimToRealOptions::repeats is at most this many: 24 start angles, every 15 deg, judge
// starts from the whole crank (CQL.md, "Sixth pass").
inline constexpr int kMaxRepeats = 24;

// SimToRealOptions::check_angles is at most this many times `repeats`.
inline constexpr int kMaxCheckAnglesPerRepeat = 4;

// The most check angles a study with `repeats` evaluations may ride: the largest multiple
// of `repeats` within kMaxCheckAnglesPerRepeat times it and the method's own bound
// (pipeline::kMaxStartCheckAngles), so a study the CLI accepts the method accepts too.
int maxCheckAngles(int repeats);

// One of the rider's ten sessions, as ridden (what the fine-tuning learned from).
struct StudySession {
  std::string adjustment;  // e.g. "rotate -10 deg"
  double start_deg = 0.0;
  double mean_rpm = 0.0;  // over the last half of the session
  Pattern pattern;
};

struct StudyRider {
  std::string spec;  // as given to the rig factory
  RiderGroup group = RiderGroup::held_out;
  std::uint64_t seed = 1;  // the method's seed (training, fine-tuning)
  std::string description;
  std::string error;  // non-empty: no result (gain 0, no win), e.g. no session moved
  std::vector<double> start_deg;
  std::vector<double> model_based_rpm, fine_tuned_rpm;  // per start angle
  std::vector<double> model_based_sd_rpm, fine_tuned_sd_rpm;
  // the delivered pattern against the model-based one; without a start check the
  // delivered pattern is the fine-tuned one and both comparisons are the same
  RiderComparison comparison;
  RiderComparison fine_tuned_comparison;  // the fine-tuned pattern, whether delivered or not
  // the method's reward per leg and step in each of those evaluations (rider_ceiling.h's
  // rewardRate with the sessions' beta): what the fine-tuning itself maximises
  std::vector<double> model_based_reward, fine_tuned_reward;
  // the start check (SimToRealOptions::start_check): short rides of both patterns from
  // checkStartAngles; empty without it
  std::vector<double> check_start_deg, check_model_based_rpm, check_fine_tuned_rpm;
  bool delivered_fine_tuned = true;
  Pattern fine_tuned;
  std::vector<StudySession> sessions;
  std::size_t transitions = 0;
  pipeline::PipelineTimings timings;
  // SimToRealOptions::ceiling: the best pattern a search on the rider itself found
  // (rider_ceiling.h), its gain over the model-based pattern's evaluations (0 when that
  // pattern does not start the rider), and the search's wall time
  std::optional<RiderCeiling> ceiling;
  double ceiling_gain_percent = 0.0;
  double ceiling_wall_s = 0.0;
};

struct StudySeed {
  std::uint64_t seed = 1;
  Pattern model_based;
  double model_rpm = 0.0;  // the selection score on the model
  int episodes = 0;
  int kept_learner = 0;
  double train_wall_s = 0.0;
};

// One group's summary over every seed: wins and losses by the spread rule, the mean and
// median gain (a rider without result counts as 0).
struct GroupSummary {
  RiderGroup group = RiderGroup::held_out;
  int riders = 0, wins = 0, losses = 0, without_result = 0, not_started = 0;
  // start failures over all repeats of the riders with a result, per pattern, and the
  // riders with a new start failure of the delivered pattern
  int model_based_start_failures = 0, fine_tuned_start_failures = 0, riders_newly_stalled = 0;
  int delivered_model_based = 0;  // riders the start check gave the model-based pattern
  double mean_gain_percent = 0.0, median_gain_percent = 0.0;
  double mean_spread_rpm = 0.0;  // over the riders with a result
  // over the riders with a ceiling search whose model-based pattern starts them: the
  // ceiling's gain and the delivered pattern's, so the share of the reachable gain
  int ceiling_riders = 0;
  double mean_ceiling_gain_percent = 0.0, median_ceiling_gain_percent = 0.0;
  double mean_delivered_gain_with_ceiling_percent = 0.0;
};
// One entry per group present, in enum order; over all seeds unless `seed` is given.
std::vector<GroupSummary> summarise(const std::vector<StudyRider>& riders,
                                    std::optional<std::uint64_t> seed = std::nullopt);

// A rider for `spec`; an error ends the study (an invalid spec, a setup it cannot ride).
using RigFactory =
    std::function<Result<std::unique_ptr<session::SessionRig>>(const std::string& spec)>;

struct SimToRealOptions {
  pipeline::PipelineOptions method;  // its seed is replaced by each of `seeds`
  std::vector<std::uint64_t> seeds{1};
  std::vector<std::string> riders;  // specs, ridden in order for every seed
  int repeats = 3;                  // evaluations per pattern, 1-kMaxRepeats start angles
  // The start check, the method's own (pipeline/start_check.h; off here unless set, so
  // the study can also measure the method without it): both patterns ride `check_s` from
  // each of checkStartAngles(checkAngleCount) on the rider, and the fine-tuned one is
  // delivered unless it loses that check (compareRepeats: a new start failure, or slower
  // beyond the spread); then the rider keeps the model-based pattern. Off: the fine-tuned
  // pattern is delivered.
  bool start_check = false;
  double check_s = 10.0;  // as long as a session; cadence after the first 5 s
  // check start angles, a multiple of `repeats` up to maxCheckAngles(repeats)
  // (0: `repeats`, checkAngleCount); more angles find stalls in narrower bands of the
  // crank, at one ride per pattern and angle each
  int check_angles = 0;
  // after the evaluations, a ceiling search on the rider from the model-based and the
  // fine-tuned patterns (rider_ceiling.h): a yardstick, not a step of the product
  bool ceiling = false;
  CeilingOptions ceiling_search;
  // more patterns the ceiling search starts from, after the model-based and the fine-tuned
  // one (e.g. the control's own ceiling, so that a rider's room is measured from the best
  // the model knows: CQL.md, "Seventh pass")
  std::vector<Pattern> ceiling_starts;
  RigFactory make_rig;
  std::function<void(const StudySeed&)> on_seed;    // after each training
  std::function<void(const StudyRider&)> on_rider;  // after each rider
  const std::atomic<bool>* cancel = nullptr;
};

// The start check's angle count: options.check_angles, or options.repeats when that is 0.
int checkAngleCount(const SimToRealOptions& options);

struct SimToRealStudy {
  std::vector<StudySeed> seeds;
  std::vector<StudyRider> riders;  // seed-major, then the options' rider order
  bool cancelled = false;
};

// Why `start` cannot be a ceiling start for a method of `muscles` groups ("" = it can).
std::string ceilingStartProblem(const Pattern& start, int muscles);

// Errors: invalid options, a seed whose training learned no pattern, a rig the factory
// cannot make, a safety stop on a rider. A rider whose sessions give no usable data is a
// result (StudyRider::error), not an error.
Result<SimToRealStudy> runSimToRealStudy(const CyclingModel& model,
                                         const SimToRealOptions& options);

// The study's closing lines: per seed and group, then per group over all seeds, e.g.
// "held-out    seed all  10 riders: fine-tuned wins 8, loses 0; gain mean +6.1 %, ...".
std::string formatSummary(const SimToRealStudy& study);

}  // namespace fes::study
