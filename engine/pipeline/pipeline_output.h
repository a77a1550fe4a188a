#pragma once
// Everything a pipeline run leaves in its output folder (pipeline/REPORT.md):
//   report.json                  fescycle.report/1
//   patterns/*.json              model_based, fine_tuned, emg, session_01..10
//   recordings/*.csv             every session and evaluation, as ridden
//   plots/*.svg (+ .png)         learning curve, pattern dials, cadence traces
//   .fescycle-outputs.json       the manifest: which files of DIR FES Cycle wrote, for
//                                which run, and whether the set is complete
// Written into a staging folder beside DIR and moved in only when all of it succeeded,
// so a failed run never leaves half a report. Into an existing DIR the set is replaced
// whole: the files of the earlier set that this one does not write (an old emg.json,
// PNGs) are removed, report.json first and back last, so a crash at any point leaves
// either this run's complete set or no report.json and an incomplete manifest (the next
// run writes the set again). Only files FES Cycle wrote (the manifest's, or its own file
// names in a folder from before manifests) are ever removed, never a user's. The project
// database (store/SCHEMA.md, project/) is not written here: the stages commit to it as
// they go, and the report is regenerated from it (project::loadRunResult).
#include <cstdint>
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
  // the project's run these outputs are of (named in the manifest); 0: none
  std::int64_t run_id = 0;
  // applied to report.json's text before it is written (the headless run's approved base)
  std::function<Result<std::string>(const std::string& report_json)> amend_report;
  // A TEST HOOK (project/test_kill_hook.h): called after each step of moving the set into
  // an existing DIR, named ("remove plots/x.png", "patterns/model_based.json", ...)
  std::function<void(const std::string& step)> step;
};

inline constexpr const char* kOutputManifest = ".fescycle-outputs.json";

// True when DIR holds the complete output set of run `run_id`: its manifest says so, or
// DIR has a report.json and no manifest (written by a fescycle from before manifests).
bool outputsComplete(const std::string& out_dir, std::int64_t run_id);

// Removes the staging folders `.DIR.partial-PID` beside DIR that a killed fescycle left
// (PID no longer a running fescycle); returns the paths removed.
std::vector<std::string> removeStaleStaging(const std::string& out_dir);

// Returns the paths written, relative to out_dir, in order.
Result<std::vector<std::string>> writePipelineOutputs(const PipelineResult& result,
                                                      ReportContext context,
                                                      const OutputOptions& options);

}  // namespace fes::pipeline
