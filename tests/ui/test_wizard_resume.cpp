// Closing the wizard and reopening it resumes on the same page with all completed work
// kept (the project database is the truth): closed during training -> the Train page, to
// learn again; closed after session 3 -> the Sessions page with sessions 1-3 intact and
// session 4 next.
#include <QTableWidget>
#include <QTreeWidget>
#include <QtTest>

#include "widgets/learning_curve_chart.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"
#include "wizard_test_support.h"

using namespace fes;
using namespace fes::ui;
using namespace fes::ui::test;

class TestWizardResume : public QObject {
  Q_OBJECT
 private slots:
  void closedDuringTrainingReopensOnTrain();
  void closedAfterSessionThreeReopensOnSessions();

 private:
  QTemporaryDir dir_;
};

void TestWizardResume::closedDuringTrainingReopensOnTrain() {
  const QString dir = dir_.path() + "/a";
  {
    auto w = openWizard(reducedBudget(dir));
    typeText(*w, "Closed Mid Training");
    QVERIFY(next(*w, kMeasurePage));
    QVERIFY(next(*w, kModelPage));
    QVERIFY(waitIdle(*w));
    QVERIFY(next(*w, kTrainPage));
    w->trainPage()->startButton()->click();
    QVERIFY(QTest::qWaitFor([&] { return w->trainPage()->chart()->episodeCount() >= 2; }, 60000));
    w->close();  // cancels the stage (nothing committed) and waits for the worker
  }
  auto w = reopenRider(dir, "Closed Mid Training");
  QVERIFY2(QTest::qWaitFor([&] { return w->currentId() == kTrainPage; }, 5000),
           qPrintable(QString("on page %1, continue %2, riders %3")
                          .arg(w->currentId())
                          .arg(w->welcomePage()->continueChoice()->isChecked())
                          .arg(w->welcomePage()->riderList()->topLevelItemCount()) +
                      QString(" next enabled %1 focus %2")
                          .arg(nextButton(*w)->isEnabled())
                          .arg(QApplication::focusWidget()
                                   ? QApplication::focusWidget()->metaObject()->className()
                                   : "none") +
                      " problem: " + [&] {
                        for (auto* l : w->welcomePage()->findChildren<QLabel*>()) {
                          if (l->accessibleName() == "Problem") return l->text();
                        }
                        return QString();
                      }()));
  QCOMPARE(w->state().next().stage, project::StageId::training);
  QVERIFY(w->trainPage()->startButton()->isEnabled());
}

void TestWizardResume::closedAfterSessionThreeReopensOnSessions() {
  const QString dir = dir_.path() + "/b";
  std::vector<double> means;
  {
    auto w = openWizard(reducedBudget(dir));
    typeText(*w, "Closed After Three");
    QVERIFY(next(*w, kMeasurePage));
    QVERIFY(next(*w, kModelPage));
    QVERIFY(waitIdle(*w));
    QVERIFY(next(*w, kTrainPage));
    w->trainPage()->startButton()->click();
    QVERIFY(waitIdle(*w, 300000));
    QVERIFY(next(*w, kRigPage));
    QVERIFY(next(*w, kSessionsPage));
    for (int k = 1; k <= 3; ++k) {
      QVERIFY(waitEnabled(w->sessionsPage()->startButton(), 10000));
      w->sessionsPage()->startButton()->click();
      QVERIFY(waitIdle(*w));
    }
    const auto r = w->state().result();
    QCOMPARE(r.sessions.size(), size_t{3});
    for (const auto& s : r.sessions) means.push_back(s.mean_rpm);
    w->close();
  }
  auto w = reopenRider(dir, "Closed After Three");
  QVERIFY(QTest::qWaitFor([&] { return w->currentId() == kSessionsPage; }, 5000));
  const auto r = w->state().result();
  QCOMPARE(r.sessions.size(), size_t{3});
  for (size_t k = 0; k < 3; ++k) QCOMPARE(r.sessions[k].mean_rpm, means[k]);
  QCOMPARE(w->state().next().session_ordinal, 4);
  QTableWidget* table = w->sessionsPage()->table();
  for (int row = 0; row < 3; ++row) QCOMPARE(table->item(row, 3)->text(), QString("done"));
  QCOMPARE(table->item(3, 3)->text(), QString("next"));
  QVERIFY(w->state().rig());  // the rig chosen before is rebuilt
  QVERIFY(w->sessionsPage()->startButton()->isEnabled());
  QVERIFY(w->sessionsPage()->startButton()->text().contains("4"));
}

QTEST_MAIN(TestWizardResume)
#include "test_wizard_resume.moc"
