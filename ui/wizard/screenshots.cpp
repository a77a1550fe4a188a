#include "wizard/screenshots.h"

#include <QAbstractButton>
#include <QApplication>
#include <QDir>
#include <QElapsedTimer>
#include <QPalette>
#include <QThread>
#include <iostream>

#include "widgets/learning_curve_chart.h"
#include "wizard/compare_page.h"
#include "wizard/finetune_page.h"
#include "wizard/measure_page.h"
#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/setup_wizard.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"

namespace fes::ui {

bool waitFor(const std::function<bool()>& done, int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (!done()) {
    if (t.elapsed() > timeout_ms) return false;
    QApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(2);
  }
  QApplication::processEvents();
  return true;
}

namespace {

class Shooter {
 public:
  Shooter(QString dir, SetupWizard& wizard) : dir_(std::move(dir)), wizard_(wizard) {}
  void shoot(const QString& name) {
    QApplication::processEvents();
    const QString path = QDir(dir_).filePath(name + ".png");
    if (wizard_.grab().save(path, "PNG")) {
      std::cout << path.toStdString() << "\n";
    } else {
      std::cerr << "fescycle: could not write " << path.toStdString() << "\n";
      ok_ = false;
    }
  }
  bool next(int expected) {
    wizard_.next();
    QApplication::processEvents();
    if (wizard_.currentId() != expected) {
      std::cerr << "fescycle: screenshots: expected page " << expected << ", on "
                << wizard_.currentId() << "\n";
      ok_ = false;
      return false;
    }
    return true;
  }
  bool idle(int timeout_ms = 600000) {
    const bool idle = waitFor([this] { return !wizard_.state().busy(); }, timeout_ms);
    ok_ = ok_ && idle;
    return idle;
  }
  bool ok() const { return ok_; }

 private:
  QString dir_;
  SetupWizard& wizard_;
  bool ok_ = true;
};

}  // namespace

int captureScreenshots(const QString& dir, WizardConfig options) {
  QDir().mkpath(dir);
  options.test_budget = true;
  if (options.projects_dir == defaultProjectsDir()) {
    options.projects_dir = QDir(dir).filePath("projects");
  }
  QDir(options.projects_dir).removeRecursively();
  SetupWizard wizard(options);
  wizard.resize(1180, 760);
  wizard.show();
  Shooter shot(dir, wizard);
  waitFor([] { return false; }, 200);

  auto* welcome = wizard.welcomePage();
  welcome->nameEdit()->setText("Alex");
  shot.shoot("01-welcome");
  if (!shot.next(kMeasurePage)) return 1;
  auto* measure = wizard.measurePage();
  shot.shoot("02-measure");
  const double horizontal = measure->field("crank_to_hip_horizontal_m")->value();
  measure->field("crank_to_hip_horizontal_m")->setValue(95.0);
  shot.shoot("03-measure-invalid");
  measure->field("crank_to_hip_horizontal_m")->setValue(horizontal);
  if (!shot.next(kModelPage)) return 1;
  shot.idle();
  waitFor([] { return false; }, 300);
  shot.shoot("04-model");
  if (!shot.next(kTrainPage)) return 1;
  shot.shoot("05-train-choose");
  auto* train = wizard.trainPage();
  train->startButton()->click();
  waitFor([&] { return train->chart()->episodeCount() >= 5 || !wizard.state().busy(); }, 600000);
  shot.shoot("06-train-running");
  shot.idle();
  waitFor([] { return false; }, 300);
  shot.shoot("07-train-done");
  if (!shot.next(kRigPage)) return 1;
  auto* rig = wizard.rigPage();
  rig->realTimeBox()->setChecked(false);
  rig->rampButton(0)->click();
  shot.idle();
  shot.shoot("08-rig");
  if (!shot.next(kSessionsPage)) return 1;
  auto* sessions = wizard.sessionsPage();
  shot.shoot("09-sessions-ready");
  for (int k = 1; k <= 10; ++k) {
    sessions->skipRest();
    if (!sessions->startButton()->isEnabled()) break;
    sessions->startButton()->click();
    shot.idle();
    if (k == 3) shot.shoot("10-sessions-3-done");
  }
  shot.shoot("11-sessions-done");
  if (!shot.next(kFineTunePage)) return 1;
  shot.shoot("12-finetune-ready");
  wizard.fineTunePage()->startButton()->click();
  shot.idle();
  shot.shoot("13-finetune-done");
  if (!shot.next(kComparePage)) return 1;
  shot.shoot("14-compare-ready");
  auto* compare = wizard.comparePage();
  compare->evaluateButton()->click();
  shot.idle();
  compare->folderEdit()->setText(QDir(dir).filePath("export"));
  compare->exportAll();
  shot.shoot("15-compare-done");
  // the Welcome page listing the rider, as a second visit sees it
  SetupWizard again(options);
  again.resize(1180, 760);
  again.show();
  again.welcomePage()->continueChoice()->setChecked(true);
  waitFor([] { return false; }, 200);
  Shooter second(dir, again);
  second.shoot("16-welcome-continue");
  if (!second.next(kComparePage)) return 1;
  // the same pages in a dark palette, and at 150 % font size
  const QPalette light = QApplication::palette();
  const QFont normal = QApplication::font();
  QPalette dark;
  dark.setColor(QPalette::Window, QColor(45, 45, 48));
  dark.setColor(QPalette::WindowText, QColor(230, 230, 230));
  dark.setColor(QPalette::Base, QColor(30, 30, 32));
  dark.setColor(QPalette::AlternateBase, QColor(50, 50, 54));
  dark.setColor(QPalette::Text, QColor(230, 230, 230));
  dark.setColor(QPalette::Button, QColor(60, 60, 64));
  dark.setColor(QPalette::ButtonText, QColor(230, 230, 230));
  dark.setColor(QPalette::Highlight, QColor(80, 140, 220));
  dark.setColor(QPalette::HighlightedText, Qt::white);
  dark.setColor(QPalette::ToolTipBase, QColor(60, 60, 64));
  dark.setColor(QPalette::ToolTipText, QColor(230, 230, 230));
  dark.setColor(QPalette::Disabled, QPalette::Text, QColor(130, 130, 130));
  dark.setColor(QPalette::Disabled, QPalette::WindowText, QColor(130, 130, 130));
  dark.setColor(QPalette::Disabled, QPalette::ButtonText, QColor(130, 130, 130));
  QApplication::setPalette(dark);
  waitFor([] { return false; }, 300);
  second.shoot("17-dark-compare");
  QApplication::setPalette(light);
  QFont large = normal;
  large.setPointSizeF(normal.pointSizeF() * 1.5);
  QApplication::setFont(large);
  SetupWizard big(options);
  big.resize(1180, 760);
  big.show();
  waitFor([] { return false; }, 200);
  Shooter third(dir, big);
  big.welcomePage()->nameEdit()->setText("Robin");
  if (!third.next(kMeasurePage)) return 1;
  waitFor([] { return false; }, 300);
  third.shoot("18-large-font-measure");
  QApplication::setFont(normal);
  return shot.ok() && second.ok() && third.ok() ? 0 : 1;
}

}  // namespace fes::ui
