#include "wizard/report_pdf.h"

#include <QCoreApplication>
#include <QDateTime>
#include <QFile>
#include <QPageSize>
#include <QPdfWriter>
#include <QTextDocument>
#include <QUrl>

#include "wizard/pattern_text.h"
#include "wizard/start_check_text.h"

namespace fes::ui {
namespace {

QString tr(const char* text) { return QCoreApplication::translate("fes::ui::Report", text); }

QString row(const QString& a, const QString& b) {
  return "<tr><td>" + a.toHtmlEscaped() + "</td><td>" + b.toHtmlEscaped() + "</td></tr>";
}

QString evaluationLabel(const std::string& label) {
  if (label == "model_based") return tr("Model-based");
  if (label == "fine_tuned") return tr("Fine-tuned");
  if (label == "emg") return tr("EMG-based");
  return QString::fromStdString(label);
}

QString cm(double m) { return QString::number(m * 100.0, 'f', 1) + " cm"; }

// The start check's rides and what they mean for the recommendation, for the record.
QString startCheckParagraphs(const pipeline::PipelineResult& r) {
  auto paragraph = [](const QString& text) { return "<p>" + text.toHtmlEscaped() + "</p>"; };
  if (!r.start_check) {
    return paragraph(tr("Not ridden: starts from other crank angles were not compared."));
  }
  const pipeline::StartCheck& check = *r.start_check;
  QString h =
      paragraph(tr("Both patterns ridden for %1 s from each crank angle, each after the rest:")
                    .arg(check.ride_s, 0, 'f', 0));
  h += startCheckTable(check, QStringLiteral("border='1' cellpadding='4'"));
  switch (pipeline::startCheckVerdict(check)) {
    case pipeline::StartCheckVerdict::start_lost:
      return h + paragraph(tr("The fine-tuned pattern did not start the rider from %1, where the "
                              "model-based one did: it is not recommended.")
                               .arg(anglesText(pipeline::newStartFailureAngles(check))));
    case pipeline::StartCheckVerdict::nobody_started:
      return h + paragraph(tr("Neither pattern started the rider in these rides."));
    case pipeline::StartCheckVerdict::start_rescued:
      return h + paragraph(tr("The fine-tuned pattern started the rider from %1, where the "
                              "model-based one did not: it is recommended.")
                               .arg(anglesText(pipeline::rescuedStartAngles(check))));
    case pipeline::StartCheckVerdict::no_start_lost:
      break;
  }
  return h + paragraph(tr("The fine-tuned pattern started the rider from every angle the "
                          "model-based one did."));
}

}  // namespace

QString reportHtml(const ReportInput& in) {
  const pipeline::PipelineResult& r = in.result;
  QString h;
  h += "<h1>" + tr("FES Cycle report").toHtmlEscaped() + "</h1>";
  h += "<p>" + tr("Rider").toHtmlEscaped() + ": <b>" + in.rider.toHtmlEscaped() + "</b><br>" +
       tr("Printed").toHtmlEscaped() + ": " +
       QLocale().toString(QDateTime::currentDateTime(), QLocale::LongFormat).toHtmlEscaped() +
       "<br>" + tr("Rig").toHtmlEscaped() + ": " + in.rig.toHtmlEscaped() + "</p>";
  h += "<h2>" + tr("Measurements").toHtmlEscaped() + "</h2><table border='1' cellpadding='4'>";
  h += row(tr("Hip behind the crank"), cm(in.setup.crank_to_hip_horizontal_m));
  h += row(tr("Hip above the crank"), cm(in.setup.crank_to_hip_vertical_m));
  h += row(tr("Crank arm"), cm(in.setup.crank_arm_m));
  h += row(tr("Thigh"), cm(in.setup.thigh_m));
  h += row(tr("Shank"), cm(in.setup.shank_m));
  h += row(tr("Seat recline"), QString::number(in.setup.seat_angle_deg, 'f', 0) + "°");
  h += row(tr("Body mass"), QString::number(in.setup.body_mass_kg, 'f', 1) + " kg");
  h += "</table>";
  h += "<h2>" + tr("Patterns").toHtmlEscaped() + "</h2>";
  h += "<p>" + tr("Muscles").toHtmlEscaped() + ": " + QString::number(in.muscles) + ", " +
       tr("reward weight beta").toHtmlEscaped() + " " + QString::number(in.beta) + "</p>";
  h += "<p><b>" + tr("Model-based").toHtmlEscaped() + "</b><br>" +
       patternText(r.model_based).toHtmlEscaped().replace('\n', "<br>") + "</p>";
  if (!r.fine_tuned.pattern.muscles.empty()) {
    h += "<p><b>" + tr("Fine-tuned").toHtmlEscaped() + "</b><br>" +
         patternText(r.fine_tuned.pattern).toHtmlEscaped().replace('\n', "<br>") + "</p>";
  }
  if (!in.dials.isNull()) h += "<p><img src='dials.png' width='600'></p>";
  h += "<h2>" + tr("Sessions").toHtmlEscaped() + "</h2><table border='1' cellpadding='4'>";
  h += "<tr><th>#</th><th>" + tr("Pattern change").toHtmlEscaped() + "</th><th>" +
       tr("Mean cadence (second half)").toHtmlEscaped() + "</th></tr>";
  for (const auto& s : r.sessions) {
    h += "<tr><td>" + QString::number(s.plan.ordinal) + "</td><td>" +
         QString::fromStdString(s.plan.adjustment.name).toHtmlEscaped() + "</td><td>" +
         QString::number(s.mean_rpm, 'f', 1) + " RPM</td></tr>";
  }
  h += "</table>";
  h += "<h2>" + tr("Evaluations").toHtmlEscaped() + "</h2>";
  if (r.evaluations.empty()) {
    h += "<p>" + tr("Not ridden yet.").toHtmlEscaped() + "</p>";
  } else {
    h += "<table border='1' cellpadding='4'>";
    for (const auto& e : r.evaluations) {
      h += row(evaluationLabel(e.label), QString::number(e.mean_rpm, 'f', 1) + " ± " +
                                             QString::number(e.sd_rpm, 'f', 1) + " RPM");
    }
    h += "</table>";
    if (const auto gain = pipeline::fineTuningGainPercent(r)) {
      h += "<p>" + tr("Fine-tuning gain").toHtmlEscaped() + ": " + QString::number(*gain, 'f', 1) +
           " %</p>";
    }
    if (!in.cadence.isNull()) h += "<p><img src='cadence.png' width='600'></p>";
    h += "<h2>" + tr("Start check").toHtmlEscaped() + "</h2>";
    h += startCheckParagraphs(r);
    if (const pipeline::Evaluation* best = pipeline::recommended(r)) {
      h += "<p><b>" +
           tr("Recommended by the method: %1").arg(evaluationLabel(best->label)).toHtmlEscaped() +
           "</b> (" +
           (r.start_check && r.start_check->prefers_fine_tuned
                ? tr("it started the rider from more crank angles")
            : r.start_check ? tr("rode fastest of the patterns the start check allows")
                            : tr("rode fastest"))
               .toHtmlEscaped() +
           ")</p>";
    }
  }
  h += "<p><small>" +
       tr("The therapist decides which pattern is used; this report is a record of the "
          "method's results, not a prescription.")
           .toHtmlEscaped() +
       "</small></p>";
  return h;
}

bool writeReportPdf(const ReportInput& input, const QString& path, QString* error) {
  QTextDocument doc;
  if (!input.dials.isNull()) {
    doc.addResource(QTextDocument::ImageResource, QUrl("dials.png"), input.dials);
  }
  if (!input.cadence.isNull()) {
    doc.addResource(QTextDocument::ImageResource, QUrl("cadence.png"), input.cadence);
  }
  doc.setHtml(reportHtml(input));
  {
    QPdfWriter writer(path);
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setResolution(150);
    writer.setTitle(tr("FES Cycle report") + " - " + input.rider);
    writer.setCreator("FES Cycle");
    doc.print(&writer);
  }
  if (!QFile::exists(path) || QFile(path).size() == 0) {
    *error = tr("Could not write %1").arg(path);
    return false;
  }
  return true;
}

}  // namespace fes::ui
