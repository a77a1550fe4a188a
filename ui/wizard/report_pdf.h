#pragma once
// The printable report of a rider's run (QPdfWriter, A4): rider, setup, the patterns (as
// text and on dials), the ten sessions, the evaluations and their cadence traces, the start
// check and the method's recommendation.
#include <QImage>
#include <QString>

#include "pipeline/pipeline.h"
#include "setup/setup.h"

namespace fes::ui {

struct ReportInput {
  QString rider;
  QString rig;  // "virtual cyclist 'typical' (typical)"
  Setup setup;
  int muscles = 2;
  double beta = 1.0;
  pipeline::PipelineResult result;
  QImage dials;    // the patterns' dials
  QImage cadence;  // the evaluations' traces
};

// The report as HTML (what the PDF is typeset from; images as "dials.png", "cadence.png").
QString reportHtml(const ReportInput& input);
// Writes the PDF; false with `error` set when the file cannot be written.
bool writeReportPdf(const ReportInput& input, const QString& path, QString* error);

}  // namespace fes::ui
