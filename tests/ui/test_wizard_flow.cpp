// A new rider walked through every page with the keyboard only (Tab / Space / Alt+letter,
// Alt+N for Next) on the reduced budget with the virtual cyclist; then the project holds
// the same patterns, sessions and evaluations as a project made by calling the engine's
// stage functions directly with the same settings and seed, and as the built
// `fescycle --headless --max-episodes 40 --learners 1 --finetune-steps 100
// --evaluation-seconds 10` writes (when the binary is built beside the test). Prints the event-loop
// latency during training and the time of each part.
#include <QCheckBox>
#include <QElapsedTimer>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QProcess>
#include <QRadioButton>
#include <QTableWidget>
#include <QtTest>

#include "pattern/pattern.h"
#include "project/rider_project.h"
#include "project/stages.h"
#include "virtual_rig/virtual_rig.h"
#include "widgets/learning_curve_chart.h"
#include "wizard/compare_page.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

class TestWizardFlow : public QObject {
  Q_OBJECT
 private slots:
  void newRiderByKeyboardMatchesTheStages();
};

namespace {

// The same method without the GUI: the stage functions in order on a plain VirtualRig.
pipeline::PipelineResult referenceRun(const Setup& setup, const project::RunSettings& settings,
                                      const QString& dir) {
  auto p = project::RiderProject::create((dir + "/reference.fescycle").toStdString(), "ref");
  if (!p) qFatal("%s", p.error().c_str());
  project::RiderProject proj = std::move(p).value();
  const auto run = project::measureStage(proj, setup, settings);
  if (!run) qFatal("%s", run.error().c_str());
  if (!project::modelStage(proj, run.value())) qFatal("model stage");
  if (!project::trainingStage(proj, run.value(), {})) qFatal("training stage");
  auto rig = devices::VirtualRig::create(
      setup, settings.rig_spec, settings.options.stimulation,
      devices::limitsFromSettings(settings.options.stimulation, "run settings").value());
  if (!rig) qFatal("%s", rig.error().c_str());
  for (int k = 0; k < 10; ++k) {
    const auto s = project::sessionStage(proj, run.value(), *rig.value(), {});
    if (!s) qFatal("%s", s.error().c_str());
  }
  if (!project::fineTuneStage(proj, run.value(), {})) qFatal("fine-tune stage");
  if (!project::evaluationStage(proj, run.value(), *rig.value(), {})) qFatal("evaluation");
  auto r = project::loadRunResult(proj, run.value());
  if (!r) qFatal("%s", r.error().c_str());
  return r.value();
}

}  // namespace

void TestWizardFlow::newRiderByKeyboardMatchesTheStages() {
  QElapsedTimer total;
  total.start();
  QTemporaryDir dir;
  QVERIFY(dir.isValid());
  auto w = openWizard(reducedBudget(dir.path()));
  QCOMPARE(w->windowTitle(), QString("FES Cycle"));
  QVERIFY(w->minimumWidth() >= 1024 && w->minimumHeight() >= 640);
  QCOMPARE(w->currentId(), int(kWelcomePage));

  // 1. Welcome: the name field has the focus; type, then Alt+N
  typeText(*w, "Keyboard Rider");
  QVERIFY(next(*w, kMeasurePage));
  // 2. Measure: the defaults are valid
  QVERIFY(next(*w, kModelPage));
  // 3. Model: built on the worker
  QVERIFY(waitIdle(*w));
  QVERIFY(next(*w, kTrainPage));
  // 4. Train: Start has the focus; Space starts it. Latency probe while it learns.
  QElapsedTimer part;
  part.start();
  QCOMPARE(QApplication::focusWidget(), w->trainPage()->startButton());
  LatencyProbe probe;
  probe.start();
  key(*w, Qt::Key_Space);
  QVERIFY(w->state().busy());
  QVERIFY(waitIdle(*w, 300000));
  probe.stop();
  probe.print("training");
  std::printf("training (reduced budget): %.1f s\n", static_cast<double>(part.elapsed()) / 1e3);
  QVERIFY(w->trainPage()->chart()->episodeCount() > 0);
  QVERIFY(!w->trainPage()->dial()->patterns().empty());
  QVERIFY(next(*w, kRigPage));
  // 5. Rig: the virtual cyclist, typical, fast (the reduced budget's default)
  QVERIFY(next(*w, kSessionsPage));
  // 6. Ten sessions: Space on the focused Start button each time
  part.restart();
  SessionsPage* sessions = w->sessionsPage();
  for (int k = 1; k <= 10; ++k) {
    QVERIFY2(waitEnabled(sessions->startButton(), 10000), qPrintable(QString::number(k)));
    if (QApplication::focusWidget() == sessions->startButton()) {
      key(*w, Qt::Key_Space);  // the page gives Start the focus once a session may start
    } else {
      altKey(*w, Qt::Key_S);  // "&Start session k"
    }
    QVERIFY(QTest::qWaitFor(
        [&] { return sessions->table()->item(k - 1, 3)->text() == QString("done"); }, 60000));
    QVERIFY(waitIdle(*w));
  }
  std::printf("ten sessions (fast): %.1f s\n", static_cast<double>(part.elapsed()) / 1e3);
  QVERIFY(next(*w, kFineTunePage));
  // 7. Fine-tune: Alt+S starts it; its page is sent the progress, paced, the last word at 100 %
  WorkerSignals finetune_signals(w->state().worker());
  altKey(*w, Qt::Key_S);
  QVERIFY(QTest::qWaitFor([&] { return w->state().busy(); }, 2000) || !w->state().busy());
  QVERIFY(waitIdle(*w));
  const auto progress = finetune_signals.progress();
  std::printf("fine-tuning progress signals: %zu\n", progress.size());
  QVERIFY(!progress.empty());
  QCOMPARE(progress.back().first, 1.0);
  QCOMPARE(progress.back().second, QString("fine-tuned pattern extracted"));
  QVERIFY(next(*w, kComparePage));
  // 8. Compare: the start check is ticked (the default three angles, their time said);
  // Alt+R rides both patterns
  QCheckBox* start_check = w->comparePage()->startCheckBox();
  QVERIFY(start_check->isEnabled() && start_check->isChecked());
  QCOMPARE(start_check->text(), QString("Also ride the &start check from 60°, 180° and 300°"));
  QCOMPARE(w->state().settings()->options.start_check_angles, 3);
  QVERIFY2(w->comparePage()->summary()->text().contains("8 rides, each after a 5-min rest: "
                                                        "about 41 min, 31 of them for the start "
                                                        "check."),
           qPrintable(w->comparePage()->summary()->text()));
  altKey(*w, Qt::Key_R);
  QVERIFY(QTest::qWaitFor([&] { return w->state().busy(); }, 2000) || !w->state().busy());
  QVERIFY(waitIdle(*w));
  QCOMPARE(w->state().next().stage, project::StageId::done);
  QVERIFY(w->button(QWizard::FinishButton)->isEnabled());
  QVERIFY(start_check->isChecked() && !start_check->isEnabled());  // the choice, kept
  const QStringList files = w->comparePage()->exportAll();
  QCOMPARE(files.size(), 4);
  for (const QString& f : files) QVERIFY2(QFileInfo(f).size() > 0, qPrintable(f));
  // the start check is on the page: its three angles and what they mean for the advice
  QString shown;
  for (const QLabel* label : w->comparePage()->findChildren<QLabel*>()) {
    if (label->text().contains("Start check")) shown = label->text();
  }
  for (const char* angle : {"60°", "180°", "300°"}) {
    QVERIFY2(shown.contains(QString::fromUtf8(angle)), qPrintable(shown));
  }
  QVERIFY2(shown.contains("Recommended: "), qPrintable(shown));

  // the project, read back, against the stages called directly
  const auto setup = w->state().setup();
  const auto settings = w->state().settings();
  QVERIFY(setup && settings);
  const pipeline::PipelineResult wizard = w->state().result();
  part.restart();
  const pipeline::PipelineResult reference = referenceRun(*setup, *settings, dir.path());
  std::printf("reference stages: %.1f s\n", static_cast<double>(part.elapsed()) / 1e3);
  QVERIFY(!wizard.model_based.muscles.empty());
  QCOMPARE(wizard.model_based, reference.model_based);
  QCOMPARE(wizard.fine_tuned.pattern, reference.fine_tuned.pattern);
  QCOMPARE(wizard.sessions.size(), size_t{10});
  QCOMPARE(wizard.sessions.size(), reference.sessions.size());
  for (size_t k = 0; k < wizard.sessions.size(); ++k) {
    QCOMPARE(wizard.sessions[k].mean_rpm, reference.sessions[k].mean_rpm);
  }
  QCOMPARE(wizard.evaluations.size(), reference.evaluations.size());
  for (size_t k = 0; k < wizard.evaluations.size(); ++k) {
    QCOMPARE(wizard.evaluations[k].mean_rpm, reference.evaluations[k].mean_rpm);
  }
  QVERIFY(wizard.start_check && reference.start_check);
  QCOMPARE(wizard.start_check->start_deg, (std::vector<double>{60.0, 180.0, 300.0}));
  QCOMPARE(wizard.start_check->model_based_rpm, reference.start_check->model_based_rpm);
  QCOMPARE(wizard.start_check->fine_tuned_rpm, reference.start_check->fine_tuned_rpm);

  // and the built `fescycle --headless` on the same budget and seed, when it is beside us
  // (build/<preset>/app/fescycle for build/<preset>/tests/ui/test_wizard_flow)
  const QString binary = QCoreApplication::applicationDirPath() + "/../../app/fescycle";
  if (!QFileInfo::exists(binary)) {
    std::printf("fescycle binary not found at %s: the --headless comparison is skipped\n",
                qPrintable(binary));
  } else {
    part.restart();
    const QString out = dir.path() + "/headless";
    // the setup as the wizard measured it (cm on screen: 39.7 cm, not the default 0.3966 m)
    const QString setup_path = dir.path() + "/measured.setup.json";
    {
      QFile f(setup_path);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(QByteArray::fromStdString(toJson(*setup)));
    }
    QProcess headless;
    headless.start(binary, {"--headless", "--max-episodes", "40", "--learners", "1",
                            "--finetune-steps", "100", "--evaluation-seconds", "10", "--seed", "1",
                            "--setup", setup_path, "--no-png", "--out", out});
    QVERIFY(headless.waitForFinished(120000));
    QCOMPARE(headless.exitCode(), 0);
    const auto model_based = loadPattern((out + "/patterns/model_based.json").toStdString());
    const auto fine_tuned = loadPattern((out + "/patterns/fine_tuned.json").toStdString());
    QVERIFY(model_based && fine_tuned);
    QCOMPARE(wizard.model_based.muscles, model_based->muscles);
    QCOMPARE(wizard.fine_tuned.pattern.muscles, fine_tuned->muscles);
    QFile report(out + "/report.json");
    QVERIFY(report.open(QIODevice::ReadOnly));
    const QJsonArray rows = QJsonDocument::fromJson(report.readAll())["sessions"].toArray();
    QCOMPARE(rows.size(), qsizetype{10});
    for (qsizetype k = 0; k < rows.size(); ++k) {
      QCOMPARE(wizard.sessions[static_cast<size_t>(k)].mean_rpm,
               rows[k].toObject()["mean_rpm"].toDouble());
    }
    std::printf("fescycle --headless (same budget and seed): %.1f s, same patterns and sessions\n",
                static_cast<double>(part.elapsed()) / 1e3);
  }
  std::printf("test_wizard_flow total: %.1f s\n", static_cast<double>(total.elapsed()) / 1e3);
}

QTEST_MAIN(TestWizardFlow)
#include "test_wizard_flow.moc"
