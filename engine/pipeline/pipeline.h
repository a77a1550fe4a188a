#pragma once
// The whole method, as the wizard and `fescycle --headless` run it (DESIGN.md, "The
// method"): customised model -> SAC -> model-based pattern -> ten sessions on the rig
// -> transitions -> offline CQL -> fine-tuned pattern -> 30-s evaluations. Runs on the
// calling thread, reports progress and honours cancellation. Writes no files: see
// pipeline_output.h for the report, recordings, plots and database.
#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "model/cycling_model.h"
#include "pipeline/start_check.h"
#include "rl/offline_finetune.h"
#include "rl/trainer.h"
#include "session/recording.h"
#include "session/rig_ports.h"
#include "session/session_plan.h"
#include "session/session_runner.h"
#include "session/transitions.h"

namespace fes::pipeline {

enum class Stage { model, training, sessions, finetuning, evaluation, done };
const char* toString(Stage stage);

struct PipelineOptions {
  int muscles = 2;
  double beta = 1.0;
  // The reward beta of the sessions' transitions, when it should differ from training's
  // (an experiment: CQL.md, "The effort penalty on slow riders"); unset = beta, the same
  // reward in both phases.
  std::optional<double> finetune_beta;
  std::uint64_t seed = 1;
  rl::TrainingOptions training;  // muscles, beta, seed are set from the fields above
  session::SessionPlanOptions plan;
  session::SessionOptions session;  // seconds come from the plan
  session::TransitionOptions transitions;
  rl::OfflineFineTuneOptions finetune;
  session::StimulationSettings stimulation;
  double evaluation_s = 30.0;
  // Rest before each evaluation. Long enough for the rider's fatigue to recover (T_rec
  // ~50 s: 300 s leaves < 1 %), so the patterns are compared on an equally fresh rider.
  double evaluation_rest_s = 300.0;
  double evaluation_start_crank_deg = 0.0;
  // The start check after the evaluations (start_check.h): both patterns ride
  // start_check_s from each of checkStartAngles(start_check_angles), each after
  // evaluation_rest_s, and a fine-tuned pattern that does not start the rider from an angle the
  // model-based one does is not recommended. 3 angles
  // (60, 180, 300 deg) is what the sim-to-real study measured; 0 = no check.
  int start_check_angles = 3;
  double start_check_s = 10.0;  // as long as a session; cadence after the first 5 s
  // A planned session the safety layer stops (with a stop the rig clears) is ridden again,
  // the same variant, start angle and rest; stopped this many times in a row, the method
  // ends: a rider or rig that stops every ride needs a person, not more stimulation. 3 is a
  // judgement: it rides past a passing fault (a starved moment of a loaded machine, one
  // stall) twice and puts a rider through at most three cut-short rides of one variant.
  int max_session_stops = 3;
  std::optional<Pattern> emg_pattern;  // evaluated too when given
  // stage, fraction of that stage done [0, 1], a short message
  std::function<void(Stage, double, const std::string&)> progress;
  // every finished training episode: episode, max_episodes, its return, best test return
  std::function<void(int, int, double, double)> on_episode;
  // every sample of every session and evaluation as it is recorded (live traces)
  std::function<void(const session::RecordingSample&)> on_sample;
  const std::atomic<bool>* cancel = nullptr;
};

// The beta of the sessions' reward: finetune_beta when set, else beta.
double sessionRewardBeta(const PipelineOptions& options);
// The model-based training as the pipeline runs it: options.training with muscles, beta
// and seed from the pipeline's own fields (no progress or cancellation).
rl::TrainingOptions modelBasedTrainingOptions(const PipelineOptions& options);

struct SessionResult {
  session::PlannedSession plan;
  session::Recording recording;
  double mean_rpm = 0.0;  // over the last half of the session
  double sd_rpm = 0.0;
  // this session's transitions: PipelineResult::transitions[first_transition, + transitions)
  std::size_t first_transition = 0;
  int transitions = 0;
  // "" for a complete session; else why it was cut short (a store::kStoppedEarlyCauses
  // cause, "safety stop" for a stop the rig cleared): then it is not one of the sessions,
  // has no transitions, and recording.stop_reason says what stopped it
  std::string stopped_early;
};

// An evaluation's figures leave out its first seconds, while the rider gets going.
inline constexpr double kEvaluationStartUpS = 5.0;

struct Evaluation {
  std::string label;  // "model_based", "fine_tuned", "emg"
  Pattern pattern;
  session::Recording recording;
  double mean_rpm = 0.0;  // after kEvaluationStartUpS (start-up)
  double sd_rpm = 0.0;
};

struct PipelineTimings {
  double model_s = 0.0, train_s = 0.0, sessions_s = 0.0, finetune_s = 0.0, evaluation_s = 0.0,
         total_s = 0.0;
};

struct PipelineResult {
  std::string rig;  // SessionRig::describe()
  rl::TrainingResult training;
  Pattern model_based;
  std::vector<SessionResult> sessions;  // the complete ones, one per planned session
  // the rides cut short (kept as stopped early, not counted, no transitions), in order
  std::vector<SessionResult> stopped_sessions;
  std::vector<rl::LegTransition> transitions;
  rl::OfflineFineTuneResult finetune;
  rl::ExtractedPattern fine_tuned;
  std::vector<Evaluation> evaluations;  // model_based, fine_tuned, then emg when given
  // the start check of the fine-tuned pattern against the model-based one; none when the
  // options have no check or there is no fine-tuned pattern to check
  std::optional<StartCheck> start_check;
  PipelineTimings timings;
  bool cancelled = false;
};

// The evaluation with this label ("model_based", "fine_tuned", "emg"), or nullptr.
const Evaluation* findEvaluation(const PipelineResult& result, const std::string& label);

// 100 (fine-tuned / model-based - 1) of the two evaluations' mean cadence; nothing when
// either is missing or the model-based pattern rode no faster than min_model_based_rpm.
std::optional<double> fineTuningGainPercent(const PipelineResult& result,
                                            double min_model_based_rpm = 0.0);

// The evaluated pattern that rode the rider fastest (ties: the earlier, so model-based
// before fine-tuned), leaving out a fine-tuned pattern the start check ruled out, and the
// model-based pattern when the check found the fine-tuned one a start rescue; nullptr
// without evaluations.
const Evaluation* recommended(const PipelineResult& result);

// Mean and sample sd of cadence over the samples with time >= from_s.
void cadenceStatistics(const session::Recording& recording, double from_s, double* mean_rpm,
                       double* sd_rpm);

// --- The method's steps, one function each. runPipeline / runRiderStages and the rider
// project's resumable stages (project/stages.h) call the same ones, so a resumed run and
// an uninterrupted one compute the same, to the bit. Each honours options.cancel and
// reports through options.progress / on_sample.

// Empty when the options can run; otherwise what is wrong.
std::string validatePipelineOptions(const PipelineOptions& options);
// 1. SAC on the model (modelBasedTrainingOptions, with options' progress and cancel).
rl::TrainingResult trainModelBased(const CyclingModel& model, const PipelineOptions& options);
// The training's pattern named "model-based"; an error when it never stimulates.
Result<Pattern> modelBasedPattern(const rl::TrainingResult& training);
// 2. The planned sessions (options.plan) of the model-based pattern.
Result<std::vector<session::PlannedSession>> plannedSessions(const PipelineOptions& options,
                                                             const Pattern& model_based);
// One planned session ridden: rest, park, ride, statistics, its transitions (the
// result's first_transition is 0). A cancelled ride ends early with stop_reason
// "cancelled" (stop_cause cancelled); the caller checks options.cancel.
//
// A ride the safety layer stopped for a fault (stale crank data, a controller lapse, a
// device's fault, a lost device, an emergency stop) is never one of the sessions, whether
// the rig clears the stop or not: it is kept as stopped early (what it rode, why) and the
// same planned session is ridden again, so fine-tuning learns from complete sessions only.
// Its transitions are left out (empty): the stimulation up to a stop was ramped off by the
// layer, not the pattern's; the states before a stale-sensor or lapse stop are the ones the
// layer no longer trusted; and with the re-ride the same variant would be in the data twice.
// A crank stall (no cadence for 4 s while stimulating) is not a fault but the rider's
// response to the variant: that ride stays one of the sessions, with its transitions up to
// the stop. Riding it again would stall again, and leaving the variants that fail out of
// the data would teach CQL only the ones that work (it would overrate the others).
struct RiddenSession {
  SessionResult session;
  std::vector<rl::LegTransition> transitions;  // empty when stopped
  // non-empty: the session was stopped by the safety layer and the stop ends the method (an
  // emergency stop, a lost device) or the rig cannot clear it: why the method ends here.
  // The recording is what was ridden until the stop.
  std::string run_ends;
  // the safety layer stopped it for a fault and the rig cleared the stop: ride it again
  bool ride_again = false;
};
// What a ride's end means for the method, by its stop cause (session::Recording::stop_cause,
// never the text, which is for people and may be reworded).
enum class StopDecision {
  session,      // complete, cancelled (the caller checks) or a crank stall: one of the sessions
  ride_again,   // a fault: kept as stopped early and ridden again when the rig clears the stop
  method_ends,  // an emergency stop (the user's to release) or a lost device: the method ends
};
StopDecision stopDecision(session::StopCause cause);
// A safety stop of this ride that makes it no session (a fault, not a crank stall).
bool stoppedForAFault(const session::Recording& recording);
// "session 3: rotate +10 deg: stopped by the safety layer (stale crank data) at 4.20 s"
std::string stoppedSessionText(const SessionResult& stopped);
Result<RiddenSession> ridePlannedSession(session::SessionRig& rig, const PipelineOptions& options,
                                         const session::PlannedSession& planned);
// 3. CQL from the model-based agent on the sessions' transitions, then the fine-tuned
// pattern extracted on the recorded states. finetune.cancelled when cancelled.
struct FineTuneStep {
  rl::OfflineFineTuneResult finetune;
  rl::ExtractedPattern fine_tuned;
};
Result<FineTuneStep> fineTuneOnSessions(const PipelineOptions& options,
                                        const std::string& model_based_agent,
                                        const std::vector<rl::LegTransition>& transitions);
// 4. What is evaluated, in order: model_based, fine_tuned, then emg when given.
std::vector<std::pair<std::string, Pattern>> evaluationCandidates(const PipelineOptions& options,
                                                                  const Pattern& model_based,
                                                                  const Pattern& fine_tuned);
// One evaluation ride on an equally rested rider.
Result<Evaluation> evaluateOnRider(session::SessionRig& rig, const PipelineOptions& options,
                                   const std::string& label, const Pattern& pattern);

// 5. The start check (start_check.h): per check angle the model-based then the fine-tuned
// pattern, each ride evaluateOnRider's with evaluation_s = start_check_s from that angle.
Result<StartCheck> runStartCheck(session::SessionRig& rig, const PipelineOptions& options,
                                 const Pattern& model_based, const Pattern& fine_tuned);
// Whether runRiderStages (and the evaluation stage) check this fine-tuned pattern.
bool startCheckApplies(const PipelineOptions& options, const Pattern& fine_tuned);

// Errors (invalid options, a safety stop that cannot be cleared) are values; the rig is
// left with the stimulator stopped.
Result<PipelineResult> runPipeline(const CyclingModel& model, session::SessionRig& rig,
                                   const PipelineOptions& options);
// Everything after training, from a given model-based training result (what a study of
// many riders with the same model shares); timings.train_s stays 0.
Result<PipelineResult> runRiderStages(session::SessionRig& rig, const PipelineOptions& options,
                                      rl::TrainingResult training);

}  // namespace fes::pipeline
