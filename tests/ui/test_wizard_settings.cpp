// The wizard's choices are the run's settings (RiderProject::updateRunSettings): the Learn
// page's muscles and purpose change the current run (no second run in the history); the
// Rig page's cyclist, currents and pulse width are stored in the run and nowhere beside
// the project, shown again on reopening, and refused once session 1 has been ridden with
// them; "Start over" after training is the only way to a new run.
#include <QDir>
#include <QtTest>

#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

class TestWizardSettings : public QObject {
  Q_OBJECT
 private slots:
  void choicesAreTheRunsSettings();

 private:
  QTemporaryDir dir_;
};

void TestWizardSettings::choicesAreTheRunsSettings() {
  QElapsedTimer clock;
  clock.start();
  auto w = openWizard(reducedBudget(dir_.path()));
  typeText(*w, "Settings Rider");
  QVERIFY(next(*w, kMeasurePage));
  QVERIFY(next(*w, kModelPage));
  QVERIFY(waitIdle(*w));
  QVERIFY(next(*w, kTrainPage));
  const auto first_run = w->state().run();
  QVERIFY(first_run);
  // Learn: 3 muscles, speed: the same run learns with them
  TrainPage* train = w->trainPage();
  QVERIFY(!train->startOverButton()->isVisible());
  train->threeMusclesButton()->click();
  train->speedButton()->click();
  train->startButton()->click();
  QVERIFY(waitIdle(*w, 300000));
  QCOMPARE(w->state().run(), first_run);
  QCOMPARE(w->state().project().store().countRows("pipeline_runs").value(), std::int64_t{1});
  auto settings = w->state().settings();
  QVERIFY(settings);
  QCOMPARE(settings->options.muscles, 3);
  QCOMPARE(settings->options.beta, betaFor(Purpose::speed));
  QCOMPARE(w->state().next().stage, project::StageId::session);
  QVERIFY(train->startOverButton()->isVisible());

  // Rig: a weak cyclist, 60 mA on the first channel, 250 us
  QVERIFY(next(*w, kRigPage));
  RigPage* rig = w->rigPage();
  rig->cyclistBox()->setCurrentIndex(rig->cyclistBox()->findData("weak"));
  rig->currentBox(0)->setValue(60.0);
  auto* pulse = rig->findChild<QDoubleSpinBox*>();
  for (auto* box : rig->findChildren<QDoubleSpinBox*>()) {
    if (box->accessibleName() == "Pulse width") pulse = box;
  }
  QVERIFY(pulse);
  pulse->setValue(250.0);
  QVERIFY(next(*w, kSessionsPage));
  settings = w->state().settings();
  QCOMPARE(settings->rig_spec, std::string("weak"));
  QCOMPARE(settings->options.stimulation.max_current_mA[0], 60.0);
  QCOMPARE(settings->options.stimulation.pulse_width_us, 250.0);
  QCOMPARE(settings->options.muscles, 3);  // the Learn page's choice stays
  const QStringList beside = QDir(dir_.path()).entryList({"*.json"}, QDir::Files);
  QVERIFY2(beside.isEmpty(), qPrintable(beside.join(", ")));

  // session 1 rides with them; then they stay
  SessionsPage* sessions = w->sessionsPage();
  QVERIFY(waitEnabled(sessions->startButton(), 10000));
  sessions->startButton()->click();
  QVERIFY(waitIdle(*w));
  QCOMPARE(w->state().next().session_ordinal, 2);
  RigChoice changed = *w->state().rigChoice();
  changed.stimulation.max_current_mA[0] = 50.0;
  QString error;
  QVERIFY(!w->state().setRigChoice(changed, &error));
  QVERIFY2(error.contains("max_current_mA cannot change any more"), qPrintable(error));
  QVERIFY2(error.contains("session 1"), qPrintable(error));
  QCOMPARE(w->state().settings()->options.stimulation.max_current_mA[0], 60.0);
  // the pace alone is this window's: no settings change
  RigChoice faster = *w->state().rigChoice();
  faster.real_time = !faster.real_time;
  QVERIFY2(w->state().setRigChoice(faster, &error), qPrintable(error));

  // a second window on the project shows the stored rig
  w->close();
  w.reset();
  {
    auto again = openWizard(reducedBudget(dir_.path()));
    QVERIFY(again->state().openProject(
        QDir(dir_.path()).absoluteFilePath(QDir(dir_.path()).entryList({"*.fescycle"}).front()),
        &error));
    QVERIFY(again->state().rigChoice());  // session 1 was ridden: the rig is rebuilt
    const RigChoice shown = again->state().runRigChoice();
    QCOMPARE(shown.cyclist, std::string("weak"));
    QCOMPARE(shown.stimulation.max_current_mA[0], 60.0);
    QCOMPARE(shown.stimulation.pulse_width_us, 250.0);
    QVERIFY(again->state().rig());
  }
  std::printf("choices as the run's settings: %.1f s\n",
              static_cast<double>(clock.elapsed()) / 1e3);
}

QTEST_MAIN(TestWizardSettings)
#include "test_wizard_settings.moc"
