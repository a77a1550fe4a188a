#pragma once
// Step 5 of the method: fine-tune the model-based agent offline, with CQL, on the
// transitions of the ten short sessions (paper: 100 s of cycling = 4,000 tuples, about
// a minute of training). A fixed number of gradient steps on minibatches drawn uniformly
// from the data; the fine-tuned policy becomes a pattern by threshold extraction, in the
// pipeline on the recorded states (extractPatternOnStates), or on the model as the
// model-based one (fineTunedPattern). Runs on the calling thread,
// reports progress and honours cancellation. Defaults and why: rl/CQL.md.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "rl/cql.h"
#include "rl/cycling_env.h"
#include "rl/pattern_extraction.h"

namespace fes::rl {

// Means over one block of `stats_every` gradient steps.
struct OfflineStepStats {
  int step = 0;              // the last step of the block (1-based)
  double critic_loss = 0.0;  // Bellman terms + conservative penalty, both critics
  double actor_loss = 0.0;
  double alpha = 0.0;
  double q_data = 0.0;     // mean Q at the data actions
  double q_uniform = 0.0;  // ... at uniform random actions (out of data, mostly)
  double q_policy = 0.0;   // ... at the policy's own samples
  double gap = 0.0;        // conservative gap, mean of the two critics (CqlStats::gap)
};

struct OfflineFineTuneOptions {
  // cql.seed is replaced by `seed`. Weight 2, the paper's (CqlConfig::weight; CQL.md,
  // "CQL weight": with the default learners 0.5 loses a rider the fine-tuned pattern no
  // longer starts, 2 gives 8 of 10 wins, +6.3 %).
  CqlConfig cql{.weight = 2.0};
  // A fixed budget (no early stop): 3,000 steps of batch 256 visit each of 4,000
  // transitions ~190 times. Measured on simulated riders, the pattern improved only from
  // ~3,000 steps on, and with the default N = 1 this takes ~3.6 s here (CQL.md).
  int gradient_steps = 3000;
  // m of the m-step returns along each session (multi_step_returns.h); 1 = one-step
  // targets. 10 steps (0.5 s, about a third of a revolution at 40 RPM): CQL.md,
  // "Multi-step returns".
  int return_steps = 10;
  std::uint64_t seed = 1;  // minibatch draws and the conservative term's samples
  int stats_every = 100;   // steps per OfflineStepStats block (and per progress call)
  std::function<void(int step, int steps, const OfflineStepStats& block)> progress;
  const std::atomic<bool>* cancel = nullptr;  // checked before every step
};

struct OfflineFineTuneResult {
  // The fine-tuned networks as a SAC agent blob ("fescycle.rl.sac-agent", the format of
  // the model-based agent): for acting, pattern extraction, or another round.
  std::string agent;
  std::string cql_agent;  // the whole CQL agent ("fescycle.rl.cql-agent"), to continue
  std::vector<OfflineStepStats> stats;  // one per block of stats_every steps
  int steps = 0;                        // gradient steps taken
  bool cancelled = false;
  double wall_s = 0.0;
};

// Errors (as values): an unreadable agent blob, no transitions, state_dim / action_dim
// not those of the agent or of LegTransition, a non-finite value in a transition (its
// index), options outside their ranges.
Result<OfflineFineTuneResult> fineTuneOffline(const std::string& sac_agent_blob,
                                              const std::vector<LegTransition>& transitions,
                                              int state_dim, int action_dim,
                                              const OfflineFineTuneOptions& options = {});

// The fine-tuned pattern: the deterministic policy of `agent_blob` (a SAC agent blob,
// e.g. OfflineFineTuneResult::agent) ridden on the model and thresholded exactly as the
// model-based pattern (extractPattern with the same options); named "fine-tuned".
// env_config.muscles must match the agent's action_dim.
Result<ExtractedPattern> fineTunedPattern(std::string_view agent_blob, const CyclingModel& model,
                                          const CyclingEnvConfig& env_config,
                                          const ExtractionOptions& options = {});

// The same agent thresholded on the recorded states themselves (extractPatternOnStates,
// a(t-1) as the rider got it): what the pipeline uses (CQL.md, "Sim-to-real study").
Result<ExtractedPattern> fineTunedPatternOnStates(std::string_view agent_blob, int muscles,
                                                  const std::vector<LegTransition>& transitions,
                                                  const ExtractionOptions& options = {});

}  // namespace fes::rl
