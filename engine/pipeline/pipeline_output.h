#pragma once
// Everything a pipeline run leaves in its output folder (pipeline/REPORT.md):
//   report.json                  fescycle.report/1
//   patterns/*.json              model_based, fine_tuned, emg, session_01..10
//   recordings/*.csv             every session and evaluation, as ridden
//   plots/*.svg (+ .png)         learning curve, pattern dials, cadence traces
// Written into a staging folder beside DIR and moved in only when all of it succeeded,
// so a failed run never leaves half a report. The project database (store/SCHEMA.md,
// project/) is not written here: the stages commit to it as they go, and the report is
// regenerated from it (project::loadRunResult).
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"
#include "pipeline/pipeline.h"
#include "pipeline/report.h"

namespace fes::pipeline {

// Renders SVG text to a PNG file (the app supplies Qt's renderer); empty = success.
using PngWriter = std::function<std::string(const std::string& svg, const std::string& path)>;

struct OutputOptions {
  std::string out_dir;
  PngWriter png;  // null: SVG only
  // the project database's path relative to out_dir, listed in report.json's files as
  // "database" (it is not written here); empty: not listed
  std::string database;
};

// Returns the paths written, relative to out_dir, in order.
Result<std::vector<std::string>> writePipelineOutputs(const PipelineResult& result,
                                                      ReportContext context,
                                                      const OutputOptions& options);

}  // namespace fes::pipeline
