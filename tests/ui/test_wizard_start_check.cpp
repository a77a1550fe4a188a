// The Compare page's start-check choice, on the reduced budget with the virtual cyclist:
// the box shows the run's count of check angles and the step's time on a real rig; Alt+S
// unticks it (the run's start_check_angles = 0, the time sentence without the check and
// what is given up) and ticks it again (the count the run had); the choice is the
// project's, so a reopened wizard shows it and ticking then restores the default three;
// riding unticked stores no start check and recommends the faster evaluation, and the page
// says the check was not ridden. The ticked path (the check ridden from 60, 180 and 300
// deg) is test_wizard_flow's.
#include <QElapsedTimer>
#include <QtTest>
#include <algorithm>

#include "wizard/compare_page.h"
#include "wizard/finetune_page.h"
#include "wizard/sessions_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

class TestWizardStartCheck : public QObject {
  Q_OBJECT
 private slots:
  void untickedRidesNoCheckAndRecommendsTheFaster();

 private:
  QTemporaryDir dir_;
};

namespace {

int storedAngles(SetupWizard& w) {
  const auto settings = w.state().settings();
  return settings ? settings->options.start_check_angles : -1;
}

// Alt+S, as a person: the box's mnemonic clicks it after a short animation; true once it
// shows `ticked`.
bool altS(SetupWizard& w, const QCheckBox* box, bool ticked) {
  altKey(w, Qt::Key_S);
  return QTest::qWaitFor([&] { return box->isChecked() == ticked; }, 2000);
}

}  // namespace

void TestWizardStartCheck::untickedRidesNoCheckAndRecommendsTheFaster() {
  QElapsedTimer clock;
  clock.start();
  const QString rider = "Start Check Rider";
  {
    auto w = openWizard(reducedBudget(dir_.path()));
    QVERIFY(trainToTheRigPage(*w, rider));
    QVERIFY(next(*w, kSessionsPage));
    SessionsPage* sessions = w->sessionsPage();
    for (int k = 1; k <= 10; ++k) {
      sessions->skipRest();
      QVERIFY2(waitEnabled(sessions->startButton(), 10000), qPrintable(QString::number(k)));
      sessions->startButton()->click();
      QVERIFY(waitIdle(*w));
    }
    QVERIFY(next(*w, kFineTunePage));
    w->fineTunePage()->startButton()->click();
    QVERIFY(waitIdle(*w));
    // a project that asks for six check angles (the CLI's --start-check-angles 6)
    auto six = *w->state().settings();
    QCOMPARE(six.options.start_check_angles, 3);  // the default
    six.options.start_check_angles = 6;
    QString error;
    QVERIFY2(w->state().updateSettings(six, &error), qPrintable(error));
    QVERIFY(next(*w, kComparePage));

    ComparePage* compare = w->comparePage();
    QCheckBox* box = compare->startCheckBox();
    QVERIFY(box->isVisible() && box->isEnabled() && box->isChecked());
    QCOMPARE(box->text(), QString("Also ride the &start check from 6 crank angles"));
    // the reduced budget: 10-s evaluations and check rides, each after a 5-min rest
    const auto o = w->state().settings()->options;
    QCOMPARE(o.evaluation_s, 10.0);
    QCOMPARE(o.start_check_s, 10.0);
    QCOMPARE(o.evaluation_rest_s, 300.0);
    const QString with_check = compare->summary()->text();
    // 2 evaluations + 12 check rides of 310 s: 72 min, 62 of them the check's
    QVERIFY2(with_check.contains("from 30°, 90°, 150°, 210°, 270° and 330°"),
             qPrintable(with_check));
    QVERIFY2(with_check.contains("14 rides, each after a 5-min rest: about 72 min, 62 of them "
                                 "for the start check."),
             qPrintable(with_check));

    // Alt+S unticks it: stored at once, the sentence without the check
    QVERIFY(altS(*w, box, false));
    QCOMPARE(storedAngles(*w), 0);
    const QString without = compare->summary()->text();
    QVERIFY(without != with_check);
    QVERIFY2(without.contains("2 rides, each after a 5-min rest: about 10 min."),
             qPrintable(without));
    QVERIFY2(without.contains("Without the start check, a fine-tuned pattern that does not get "
                              "you going from another crank angle may be recommended."),
             qPrintable(without));
    QVERIFY2(!without.contains("Then the start check"), qPrintable(without));
    QVERIFY2(!without.contains("for the start check"), qPrintable(without));
    // ticked again: the six the run had
    QVERIFY(altS(*w, box, true));
    QCOMPARE(storedAngles(*w), 6);
    QCOMPARE(compare->summary()->text(), with_check);
    QVERIFY(altS(*w, box, false));
    QCOMPARE(storedAngles(*w), 0);
    w->close();
  }
  {
    // reopened: the project's choice; ticking restores the default, three angles
    auto w = reopenRider(dir_.path(), rider);
    QVERIFY(QTest::qWaitFor([&] { return w->currentId() == kComparePage; }, 5000));
    ComparePage* compare = w->comparePage();
    QCheckBox* box = compare->startCheckBox();
    QVERIFY(box->isEnabled());
    QVERIFY(!box->isChecked());
    QCOMPARE(box->text(), QString("Also ride the &start check from 60°, 180° and 300°"));
    QVERIFY(compare->summary()->text().contains("Without the start check"));
    QVERIFY(altS(*w, box, true));
    QCOMPARE(storedAngles(*w), 3);
    QVERIFY2(compare->summary()->text().contains(
                 "from 60°, 180° and 300°, so a fine-tuned pattern that cannot get you going "
                 "from where the model-based one does is not recommended."),
             qPrintable(compare->summary()->text()));
    QVERIFY2(compare->summary()->text().contains("8 rides, each after a 5-min rest: about 41 "
                                                 "min, 31 of them for the start check."),
             qPrintable(compare->summary()->text()));
    QVERIFY(altS(*w, box, false));
    QCOMPARE(storedAngles(*w), 0);

    // a ride stopped (as the worker reports it: the virtual cyclist rides too fast for a
    // cancel to land reliably): the page says so above what to do next
    emit w->state().workFinished(WorkKind::evaluation, true, true, {});
    QVERIFY2(compare->summary()->text().startsWith(
                 "<b>Stopped; nothing was kept. Ride again when ready.</b><br>Ride each pattern"),
             qPrintable(compare->summary()->text()));
    emit w->state().workFinished(WorkKind::evaluation, false, false, "the rig <lost>");
    QVERIFY2(compare->summary()->text().startsWith(
                 "<b>The evaluation did not complete: the rig &lt;lost&gt;</b><br>Ride each"),
             qPrintable(compare->summary()->text()));
    QVERIFY(compare->evaluateButton()->isEnabled());
    QVERIFY(box->isEnabled() && !box->isChecked());

    // ride unticked: the evaluations alone
    compare->evaluateButton()->click();
    QVERIFY(w->state().busy());
    QVERIFY(!box->isEnabled());  // not while riding
    QVERIFY(waitIdle(*w));
    QCOMPARE(w->state().next().stage, project::StageId::done);
    QCOMPARE(storedAngles(*w), 0);
    const pipeline::PipelineResult r = w->state().result();
    QCOMPARE(r.evaluations.size(), size_t{2});
    QVERIFY(!r.start_check);
    const auto faster =
        std::max_element(r.evaluations.begin(), r.evaluations.end(),
                         [](const pipeline::Evaluation& a, const pipeline::Evaluation& b) {
                           return a.mean_rpm < b.mean_rpm;
                         });
    const pipeline::Evaluation* best = pipeline::recommended(r);
    QVERIFY(best);
    QCOMPARE(best->label, faster->label);
    QCOMPARE(compare->patternChoice()->currentData().toString(),
             QString::fromStdString(faster->label));
    // the page: the check not ridden, no table; the box shows the choice and stays
    const QString shown = compare->summary()->text();
    QVERIFY2(shown.contains("<b>Start check</b>: not ridden"), qPrintable(shown));
    QVERIFY2(!shown.contains("<table"), qPrintable(shown));
    QVERIFY2(shown.contains("(rode fastest)."), qPrintable(shown));
    QVERIFY(!box->isChecked());
    QVERIFY(!box->isEnabled());
    w->close();
  }
  {
    // a later visit shows the same
    auto w = reopenRider(dir_.path(), rider);
    QVERIFY(QTest::qWaitFor([&] { return w->currentId() == kComparePage; }, 5000));
    QCheckBox* box = w->comparePage()->startCheckBox();
    QVERIFY(!box->isChecked());
    QVERIFY(!box->isEnabled());
    QVERIFY(w->comparePage()->summary()->text().contains("not ridden"));
  }
  std::printf("the start-check choice: %.1f s\n", static_cast<double>(clock.elapsed()) / 1e3);
}

QTEST_MAIN(TestWizardStartCheck)
#include "test_wizard_start_check.moc"
