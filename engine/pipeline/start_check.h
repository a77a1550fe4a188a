#pragma once
// The start check (CQL.md, "Start failures and the start check"): before the fine-tuned
// pattern is recommended, both patterns ride short rides from crank angles the 30-s
// evaluation does not start from. A fine-tuned pattern that does not get the rider going
// from an angle the model-based one does is ruled out: a home cyclist alone cannot push the crank
// past a dead spot, and one ride from 0 deg cannot see that. The sim-to-real study
// (study/sim_to_real.h) measures the method with the same rides and the same rule.
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "pattern/pattern.h"
#include "session/recording.h"

namespace fes::pipeline {

// PipelineOptions::start_check_angles is at most this many.
inline constexpr int kMaxStartCheckAngles = 32;

// Below this a ride's mean cadence is a crawl, not cycling: a start failure.
inline constexpr double kCyclingRpm = 5.0;

// A ride whose mean cadence reached kCyclingRpm: the pattern got the rider cycling.
inline bool startsCycling(double rpm) { return rpm >= kCyclingRpm; }

// The mean of per-start cadences with a start failure (below kCyclingRpm) as 0: the score
// of a pattern ridden from several start angles.
double cyclingMean(const std::vector<double>& rpm_per_start);

// `count` evenly spaced start angles, each halfway between two of a lattice of `count`
// from 0 (3: 60, 180, 300; 6: 30, 90, ..., 330). With `count` a multiple of the
// evaluations' start angles (evenly spaced from 0) it never rides one of their starts.
std::vector<double> checkStartAngles(int count);

// Two patterns' rides from the same start angles (mean cadence after start-up, one entry
// per angle) compared. A ride below kCyclingRpm is a start failure: the pattern did not get
// the rider cycling from that angle, and its cadence counts as 0 (a rider who stalls rides
// nowhere), so a pattern that stalls from some angles can neither hide behind a wide spread
// nor be a tie.
struct RepeatComparison {
  double model_based_rpm = 0.0;  // mean over the angles, start failures as 0
  double fine_tuned_rpm = 0.0;
  // the larger of the two patterns' ranges (max - min) over the angles it started from:
  // how much a ride of the same cycling pattern varies by where it starts
  double spread_rpm = 0.0;
  double gain_rpm = 0.0;               // fine_tuned_rpm - model_based_rpm
  double gain_percent = 0.0;           // 100 (ft / mb - 1); 0 when mb < kCyclingRpm
  int model_based_start_failures = 0;  // rides below kCyclingRpm
  int fine_tuned_start_failures = 0;
  // start angles the model-based pattern started from and the fine-tuned one did not
  int new_start_failures = 0;
  bool comparable = false;  // either pattern cycles (mean >= kCyclingRpm)
  // comparable, no new start failure and gain_rpm > spread_rpm
  bool win = false;
  // comparable and a new start failure or -gain_rpm > spread_rpm
  bool loss = false;
};
// The comparison of equally long, non-empty lists of per-start-angle cadences.
RepeatComparison compareRepeats(const std::vector<double>& model_based_rpm,
                                const std::vector<double>& fine_tuned_rpm);

// The sim-to-real study's delivery rule on the check's rides (per angle), where no
// evaluation decides: deliver the fine-tuned pattern? Yes unless it loses them (compareRepeats: a
// new start failure, or slower beyond the spread); a start gained counts.
bool startCheckDeliversFineTuned(const std::vector<double>& model_based_rpm,
                                 const std::vector<double>& fine_tuned_rpm);

// The check as ridden: per angle, the model-based then the fine-tuned pattern, each after
// the evaluations' rest, for options.start_check_s. What it decides in the product: the
// fine-tuned pattern may be recommended only when it started the rider from every check
// angle the model-based one did. Its cadence is the 30-s evaluation's to judge (the
// recommendation is the faster evaluation): a 10-s ride measured after 5 s sees the first
// seconds of cycling, where acceleration counts more than the steady cadence (CQL.md,
// "Fifth pass"), and its spread between angles can be a few tenths of an RPM, so "slower
// beyond the spread" there refused a fine-tuned pattern that won its evaluations by 7 %
// ("Sixth pass"). The sim-to-real study's delivery rule (startCheckDeliversFineTuned) has
// no evaluation to lean on and keeps both criteria.
struct StartCheck {
  double ride_s = 0.0;
  std::vector<double> start_deg;
  std::vector<double> model_based_rpm, fine_tuned_rpm;  // per start angle
  std::vector<session::Recording> model_based_rides, fine_tuned_rides;
  RepeatComparison comparison;
  // no new start failure (comparison.new_start_failures == 0): the product may recommend
  // the fine-tuned pattern
  bool allows_fine_tuned = true;
  // a start rescue: allowed, it started the rider from angles the model-based pattern did
  // not, and it rode faster over the check with a failed start as 0 RPM. The product then
  // recommends it even where the model-based pattern rode faster in its one evaluation:
  // a lone rider needs a pattern that gets going from wherever the crank rests (CQL.md,
  // "Start rescues")
  bool prefers_fine_tuned = false;
};

// The check angles the model-based pattern started the rider from and the fine-tuned one
// did not (comparison.new_start_failures of them), in check order.
std::vector<double> newStartFailureAngles(const StartCheck& check);
// The check angles the fine-tuned pattern started the rider from and the model-based one
// did not, in check order.
std::vector<double> rescuedStartAngles(const StartCheck& check);

// comparison, allows_fine_tuned and prefers_fine_tuned of the rides' cadences (per check angle)
void judgeStartCheck(StartCheck* check);

// What a judged check says, the first that holds in this order; every text for people
// (describeStartCheck, the Compare page, the printed report) tells this one.
enum class StartCheckVerdict {
  start_lost,      // the fine-tuned pattern did not start the rider from a model-based start
  nobody_started,  // neither pattern cycled over the check
  start_rescued,   // prefers_fine_tuned
  no_start_lost,   // allowed, and no rescue
};
StartCheckVerdict startCheckVerdict(const StartCheck& check);

// One line for people: "start check (10-s rides from 60, 180 and 300 deg): the fine-tuned
// pattern did not start the rider from 180 deg, where the model-based one did; the
// model-based pattern is recommended".
std::string describeStartCheck(const StartCheck& check);

}  // namespace fes::pipeline
