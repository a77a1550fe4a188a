#pragma once
// The settings a pipeline run used, as JSON objects: report.json's `settings`, and the
// `settings_json` columns of the database's pipeline_runs and training_runs rows, so a
// stored pattern can be traced to the reward and hyper-parameters that produced it.
#include <string>

#include "pipeline/pipeline.h"

namespace fes::pipeline {

// The whole run: muscles, beta, finetune_beta, seed, the session plan, the evaluations
// and the fine-tuning (REPORT.md, `settings`).
std::string runSettingsJson(const PipelineOptions& options);
// The model-based SAC training: its reward, seed, episode budget and hyper-parameters.
std::string sacSettingsJson(const PipelineOptions& options);
// The offline CQL fine-tuning: the sessions' reward beta, steps, weight, returns.
std::string cqlSettingsJson(const PipelineOptions& options);

}  // namespace fes::pipeline
