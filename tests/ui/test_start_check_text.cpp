// What the Compare page tells the rider about the start check (wizard/start_check_text.h),
// for each verdict the engine's judgeStartCheck gives on rides built by hand.
#include <QtTest>

#include "../support/judged_start_check.h"
#include "pipeline/start_check.h"
#include "wizard/start_check_text.h"

using namespace fes;

class TestStartCheckText : public QObject {
  Q_OBJECT
 private slots:
  void anglesAreListedInWords();
  void eachVerdictIsToldToTheRider();
};

using fes::testing::judgedStartCheck;

void TestStartCheckText::anglesAreListedInWords() {
  QCOMPARE(ui::anglesText({60.0, 180.0, 300.0}), QString("60°, 180° and 300°"));
  QCOMPARE(ui::anglesText({90.0, 270.0}), QString("90° and 270°"));
  QCOMPARE(ui::anglesText({180.0}), QString("180°"));
  QCOMPARE(ui::anglesText({}), QString());
}

void TestStartCheckText::eachVerdictIsToldToTheRider() {
  // a start lost: not recommended, naming the angle
  const QString lost =
      ui::startCheckForRider(judgedStartCheck({39.0, 40.0, 41.0}, {42.0, 0.2, 43.0}));
  QVERIFY2(lost.startsWith("<b>Start check</b> (10-s rides from each angle):<table"),
           qPrintable(lost));
  QVERIFY2(lost.contains("<td align=\"right\">did not start</td>"), qPrintable(lost));
  QVERIFY2(lost.contains("did not get you going from 180°, where the model-based one did, so it "
                         "is not recommended."),
           qPrintable(lost));
  // a start rescue: recommended, naming the angles the model-based pattern missed
  const QString rescue =
      ui::startCheckForRider(judgedStartCheck({0.1, 40.0, 0.0}, {42.0, 42.5, 43.0}));
  QVERIFY2(rescue.contains("got you going from 60° and 300°, where the model-based one did not, "
                           "so it is recommended."),
           qPrintable(rescue));
  // no start lost or won
  const QString same =
      ui::startCheckForRider(judgedStartCheck({39.0, 40.0, 41.0}, {38.0, 39.0, 40.0}));
  QVERIFY2(same.contains("got you going from every angle the model-based one did."),
           qPrintable(same));
  QVERIFY2(!same.contains("recommended"), qPrintable(same));
  // nobody moved
  const QString none = ui::startCheckForRider(judgedStartCheck({0.1, 0.0, 0.3}, {0.2, 0.1, 0.0}));
  QVERIFY2(none.contains("Neither pattern got you going in these rides."), qPrintable(none));
}

QTEST_MAIN(TestStartCheckText)
#include "test_start_check_text.moc"
