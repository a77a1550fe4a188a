#pragma once
// What a training leaves besides its agent blob, as the JSON of training_runs.summary_json:
// the SAC learning curve, selection and extracted pattern (rl::TrainingResult), and the CQL
// fine-tuning's steps, loss blocks and the fine-tuned extraction. Read back exactly (every
// double round-trips), so the reports regenerated from the project are the ones the run
// would have written. The agents themselves are BLOBs (training_runs.agent, continuation).
#include <string>

#include "core/result.h"
#include "pipeline/pipeline.h"

namespace fes::project {

std::string sacSummaryJson(const rl::TrainingResult& training);
// Fills everything but `agent` (a BLOB) and `cancelled`.
Result<rl::TrainingResult> sacSummaryFromJson(const std::string& json, const std::string& where);

std::string cqlSummaryJson(const rl::OfflineFineTuneResult& finetune,
                           const rl::ExtractedPattern& fine_tuned);
// Fills steps, stats, wall_s of `finetune` and curve, steady, start_gap of `fine_tuned`
// (the patterns and agents are rows and BLOBs of their own).
Result<bool> cqlSummaryFromJson(const std::string& json, const std::string& where,
                                rl::OfflineFineTuneResult* finetune,
                                rl::ExtractedPattern* fine_tuned);

}  // namespace fes::project
