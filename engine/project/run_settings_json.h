#pragma once
// A run's settings (RunSettings) as the JSON stored in pipeline_runs.settings_json: the
// report's `settings` object (pipeline/run_settings.h) followed by "run", every field a
// resumed run needs to go on exactly as it began (doubles round-trip to the bit).
// Fields of PipelineOptions not listed in run_settings_json.cpp take this build's
// defaults when read back; callbacks and the cancel flag are never settings.
#include <string>
#include <vector>

#include "core/result.h"
#include "project/rider_project.h"

namespace fes::project {

std::string runSettingsToJson(const RunSettings& settings);
// Errors name `where` and the field.
Result<RunSettings> runSettingsFromJson(const std::string& json, const std::string& where);
// The first setting whose value differs, as "max_episodes: 80 in the project, 40 given";
// empty when the two are the same run.
std::string firstSettingDifference(const RunSettings& stored, const RunSettings& given);

// One setting whose value differs: its key in the stored "run" object and the two values
// as JSON text.
struct SettingDifference {
  std::string field, stored, given;
  std::string text() const;  // "max_episodes: 80 in the project, 40 given"
};
// Every setting whose value differs, in the stored order (label and the approved base
// included; firstSettingDifference leaves those out).
std::vector<SettingDifference> settingDifferences(const RunSettings& stored,
                                                  const RunSettings& given);
// The stage whose completion fixes a setting (the first stage that uses it): measure for
// the approved base (set when the run starts), training for muscles, beta, seed and the SAC
// options, session (session 1) for the rig, stimulation, plan, session and transition
// options, finetuning for the CQL options and finetune_beta, evaluation for the
// evaluation's; done for the label, which no stage uses.
StageId settingFixedBy(const std::string& field);

}  // namespace fes::project
