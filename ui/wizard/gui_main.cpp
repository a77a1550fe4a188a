#include "wizard/gui_main.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <iostream>

#include "wizard/screenshots.h"
#include "wizard/setup_wizard.h"
#include "wizard/wizard_config.h"

namespace fes::ui {

bool displayAvailable() {
  const QByteArray platform = qgetenv("QT_QPA_PLATFORM");
  if (platform.startsWith("offscreen") || platform.startsWith("minimal")) return false;
  return !qEnvironmentVariableIsEmpty("DISPLAY") || !qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY");
}

bool isGuiOption(const QString& a) {
  return a == "--gui" || a == "--test-budget" || a.startsWith("--projects") ||
         a.startsWith("--screenshots");
}

bool wantsGui(const QStringList& arguments) {
  if (arguments.contains("--gui")) return true;
  for (int k = 1; k < arguments.size(); ++k) {
    const QString& a = arguments[k];
    if (isGuiOption(a)) continue;
    // the value of --projects DIR / --screenshots DIR
    if (k > 1 && (arguments[k - 1] == "--projects" || arguments[k - 1] == "--screenshots")) {
      continue;
    }
    return false;
  }
  return displayAvailable();
}

int runWizard(const QStringList& arguments, const QString& resources_dir) {
  QCommandLineParser parser;
  parser.setApplicationDescription("FES Cycle setup wizard");
  const QCommandLineOption gui("gui", "Open the setup wizard (even without a detected display).");
  const QCommandLineOption projects("projects", "Folder of the rider projects.", "DIR",
                                    defaultProjectsDir());
  const QCommandLineOption budget(
      "test-budget",
      "Reduced budget for tests and rehearsals (also FESCYCLE_TEST_BUDGET=1): 40 episodes, "
      "1 learner, 100 fine-tuning steps, 10-s evaluations, fast sessions.");
  const QCommandLineOption seed("seed", "The method's seed.", "N", "1");
  const QCommandLineOption shots("screenshots",
                                 "Walk a rehearsal rider through every page on the reduced "
                                 "budget and save each page as PNG in DIR, then quit.",
                                 "DIR");
  parser.addOptions({gui, projects, budget, seed, shots});
  parser.addHelpOption();
  if (!parser.parse(arguments)) {
    std::cerr << "fescycle: " << parser.errorText().toStdString() << "\n";
    return 2;
  }
  WizardConfig options;
  options.projects_dir = parser.value(projects);
  options.test_budget = parser.isSet(budget) || testBudgetFromEnvironment();
  options.resources_dir = resources_dir;
  bool seed_ok = false;
  options.seed = parser.value(seed).toULongLong(&seed_ok);
  if (!seed_ok) {
    std::cerr << "fescycle: --seed = " << parser.value(seed).toStdString()
              << " is not a whole number\n";
    return 2;
  }
  if (parser.isSet(shots)) return captureScreenshots(parser.value(shots), options);
  SetupWizard wizard(options);
  wizard.show();
  return QApplication::exec();
}

}  // namespace fes::ui
