// The printed report's start check and recommendation (wizard/report_pdf.h): a result
// built by hand, its check judged by the engine (pipeline::judgeStartCheck), and what a
// therapist reads in the report's HTML for each verdict.
#include <QtTest>

#include "../support/judged_start_check.h"
#include "pipeline/start_check.h"
#include "wizard/report_pdf.h"

using namespace fes;

class TestReportHtml : public QObject {
  Q_OBJECT
 private slots:
  void aFineTunedPatternThatLosesAStartIsNotRecommended();
  void aFineTunedPatternThatStartsEverywhereIsRecommendedWhenFaster();
  void aRunWithoutTheCheckSaysSo();
};

namespace {

ui::ReportInput evaluated(double model_based_rpm, double fine_tuned_rpm) {
  ui::ReportInput in;
  in.rider = "Report Rider";
  pipeline::PipelineResult& r = in.result;
  r.model_based.muscles = {{MuscleGroup::quadriceps, 280.0, 90.0}};
  r.fine_tuned.pattern.muscles = {{MuscleGroup::quadriceps, 270.0, 85.0}};
  pipeline::Evaluation mb, ft;
  mb.label = "model_based";
  mb.mean_rpm = model_based_rpm;
  ft.label = "fine_tuned";
  ft.mean_rpm = fine_tuned_rpm;
  r.evaluations = {mb, ft};
  return in;
}

void check(ui::ReportInput* in, std::vector<double> model_based, std::vector<double> fine_tuned) {
  in->result.start_check =
      fes::testing::judgedStartCheck(std::move(model_based), std::move(fine_tuned));
}

}  // namespace

void TestReportHtml::aFineTunedPatternThatLosesAStartIsNotRecommended() {
  ui::ReportInput in = evaluated(40.0, 43.0);         // faster in the evaluation...
  check(&in, {39.0, 40.0, 41.0}, {42.0, 0.2, 43.0});  // ...but stalls from 180 deg
  QVERIFY(!in.result.start_check->allows_fine_tuned);
  const QString h = ui::reportHtml(in);
  QVERIFY2(h.contains("<h2>Start check</h2>"), qPrintable(h));
  QVERIFY2(h.contains("ridden for 10 s from each crank angle"), qPrintable(h));
  QVERIFY2(h.contains("<tr><td>180°</td><td align=\"right\">40.0 RPM</td><td "
                      "align=\"right\">did not start</td></tr>"),
           qPrintable(h));
  QVERIFY2(h.contains("did not start the rider from 180°, where the model-based one did"),
           qPrintable(h));
  QVERIFY2(h.contains("<b>Recommended by the method: Model-based</b> (rode fastest of the "
                      "patterns the start check allows)"),
           qPrintable(h));
}

void TestReportHtml::aFineTunedPatternThatStartsEverywhereIsRecommendedWhenFaster() {
  ui::ReportInput in = evaluated(40.0, 43.0);
  check(&in, {39.0, 40.0, 41.0}, {42.0, 42.5, 43.0});
  const QString h = ui::reportHtml(in);
  QVERIFY2(h.contains("started the rider from every angle the model-based one did"), qPrintable(h));
  QVERIFY2(h.contains("<tr><td>300°</td><td align=\"right\">41.0 RPM</td><td "
                      "align=\"right\">43.0 RPM</td></tr>"),
           qPrintable(h));
  QVERIFY2(h.contains("<b>Recommended by the method: Fine-tuned</b>"), qPrintable(h));
  // a start rescue: recommended though slower in the evaluation
  in.result.evaluations[1].mean_rpm = 38.0;
  check(&in, {0.1, 40.0, 41.0}, {42.0, 42.5, 43.0});
  QVERIFY(in.result.start_check->prefers_fine_tuned);
  const QString rescue = ui::reportHtml(in);
  QVERIFY2(rescue.contains("started the rider from 60°, where the model-based one did not"),
           qPrintable(rescue));
  QVERIFY2(rescue.contains("<b>Recommended by the method: Fine-tuned</b> (it started the rider "
                           "from more crank angles)"),
           qPrintable(rescue));
  // neither pattern moving the rider is said as such, not as a clean start
  check(&in, {0.1, 0.0, 0.3}, {0.2, 0.1, 0.0});
  const QString none = ui::reportHtml(in);
  QVERIFY2(none.contains("Neither pattern started the rider in these rides."), qPrintable(none));
  QVERIFY2(!none.contains("from every angle"), qPrintable(none));
  // a start lost at a crawl is told as lost, as the Compare page and the engine tell it
  check(&in, {6.0, 0.0, 0.0}, {0.0, 0.0, 0.0});
  const QString crawl = ui::reportHtml(in);
  QVERIFY2(crawl.contains("did not start the rider from 60°, where the model-based one did"),
           qPrintable(crawl));
}

void TestReportHtml::aRunWithoutTheCheckSaysSo() {
  ui::ReportInput in = evaluated(41.0, 40.0);
  const QString h = ui::reportHtml(in);
  QVERIFY2(h.contains("Not ridden: starts from other crank angles were not compared."),
           qPrintable(h));
  QVERIFY2(h.contains("<b>Recommended by the method: Model-based</b> (rode fastest)"),
           qPrintable(h));
  // before the evaluations there is nothing to recommend or check
  in.result.evaluations.clear();
  const QString before = ui::reportHtml(in);
  QVERIFY2(before.contains("Not ridden yet."), qPrintable(before));
  QVERIFY2(!before.contains("Start check"), qPrintable(before));
  QVERIFY2(!before.contains("Recommended"), qPrintable(before));
}

QTEST_MAIN(TestReportHtml)
#include "test_report_html.moc"
