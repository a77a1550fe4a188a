#pragma once
// A run's settings (RunSettings) as the JSON stored in pipeline_runs.settings_json: the
// report's `settings` object (pipeline/run_settings.h) followed by "run", every field a
// resumed run needs to go on exactly as it began (doubles round-trip to the bit).
// Fields of PipelineOptions not listed in run_settings_json.cpp take this build's
// defaults when read back; callbacks and the cancel flag are never settings.
#include <string>

#include "core/result.h"
#include "project/rider_project.h"

namespace fes::project {

std::string runSettingsToJson(const RunSettings& settings);
// Errors name `where` and the field.
Result<RunSettings> runSettingsFromJson(const std::string& json, const std::string& where);
// The first setting whose value differs, as "max_episodes: 80 in the project, 40 given";
// empty when the two are the same run.
std::string firstSettingDifference(const RunSettings& stored, const RunSettings& given);

}  // namespace fes::project
