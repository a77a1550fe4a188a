#pragma once
// report.json ("fescycle.report/1"): what the pipeline did and found, with every
// pattern, the ten sessions, the evaluations and the timings. Documented field by field
// in pipeline/REPORT.md.
#include <string>

#include "pipeline/pipeline.h"
#include "setup/setup.h"

namespace fes::pipeline {

inline constexpr const char* kReportFormat = "fescycle.report/1";

struct ReportContext {
  std::string version;       // fescycle version
  std::string setup_source;  // the setup file (or "default")
  Setup setup;
  std::string rider_spec;  // what the user asked for (--cyclist)
  PipelineOptions options;
  double model_build_s = 0.0;
  // relative paths of the files written beside the report, by role
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> session_recordings;  // one per session, same order
};

// Pretty-printed JSON (2-space indent), deterministic key order.
std::string reportJson(const PipelineResult& result, const ReportContext& context);

}  // namespace fes::pipeline
