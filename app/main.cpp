// fescycle: command-line entry point. Wiring only: every command drives the engine.
//   fescycle [--gui] [--projects DIR] [--test-budget] [--seed N] [--screenshots DIR]
//       the setup wizard (ui/wizard/); without --gui only when a display exists,
//       otherwise no arguments run --headless as before
//   fescycle --therapist [--projects DIR] [PROJECT...]   the therapist's workspace
//   fescycle --headless [--setup FILE] [--cyclist PROFILE|SEED] [--out DIR] ...
//       the whole method without a display (see --help)
//   fescycle simulate --setup FILE --pattern FILE --seconds T [--start-deg A] [--json]
//   fescycle train --setup FILE [--muscles 2|3] [--seed N] [--beta B] --out DIR
#include <QApplication>
#include <QCoreApplication>
#include <QStringList>
#include <iostream>
#include <string_view>

#include "emg_command.h"
#include "exit_codes.h"
#include "headless_command.h"
#include "png_export.h"
#include "resource_paths.h"
#include "simulate_command.h"
#include "study_command.h"
#include "therapist/therapist_main.h"
#include "train_command.h"
#include "wizard/gui_main.h"

int main(int argc, char** argv) {
  fes::app::dropRuntimeDirWarnings();
  {
    // the wizard: `--gui`, or no command-line arguments (GUI options aside) on a display
    QStringList raw;
    for (int i = 0; i < argc; ++i) raw << QString::fromLocal8Bit(argv[i]);
    if (fes::ui::wantsTherapist(raw)) {  // the therapist's workspace (ui/therapist/)
      if (const int refused = fes::ui::therapistRefusal(raw); refused >= 0) return refused;
      QApplication app(argc, argv);
      QCoreApplication::setApplicationName("fescycle");
      QCoreApplication::setApplicationVersion(FES_VERSION);
      return fes::ui::runTherapist(QCoreApplication::arguments());
    }
    if (fes::ui::wantsGui(raw) && !raw.contains("--help") && !raw.contains("-h")) {
      QApplication app(argc, argv);
      QCoreApplication::setApplicationName("fescycle");
      QCoreApplication::setApplicationVersion(FES_VERSION);
      return fes::ui::runWizard(QCoreApplication::arguments(),
                                QString::fromStdString(fes::app::resourcesDir()));
    }
  }
  // the headless job renders PNG plots, which needs a (offscreen) QGuiApplication; the
  // other commands stay plain QCoreApplications
  bool headless = argc == 1;
  for (int i = 1; i < argc; ++i) headless = headless || std::string_view(argv[i]) == "--headless";
  const bool is_command = argc >= 2 && argv[1][0] != '-';
  const auto app = fes::app::createApplication(argc, argv, headless && !is_command);
  QCoreApplication::setApplicationName("fescycle");
  QCoreApplication::setApplicationVersion(FES_VERSION);
  const QStringList args = QCoreApplication::arguments();
  if (args.size() >= 2 && args.at(1) == "simulate") return fes::app::runSimulateCommand(args);
  if (args.size() >= 2 && args.at(1) == "train") return fes::app::runTrainCommand(args);
  if (args.size() >= 2 && args.at(1) == "study") return fes::app::runStudyCommand(args);
  if (args.size() >= 2 && args.at(1) == "emg") return fes::app::runEmgCommand(args);
  if (args.contains("--version")) {
    std::cout << "fescycle " << FES_VERSION << "\n";
    return fes::app::kExitOk;
  }
  if (args.contains("--help") || args.contains("-h")) {
    std::cout
        << "usage: fescycle [--gui] [--projects DIR] [--test-budget] [--seed N] "
           "[--screenshots DIR]\n"
           "       (the setup wizard; the default when a display exists)\n"
           "       fescycle --therapist [--projects DIR] [PROJECT...]\n"
           "       (the therapist's workspace)\n"
           "       fescycle [--headless [--setup FILE] [--muscles 2|3] [--seed N] "
           "[--beta B] [--finetune-beta B] [--cyclist PROFILE|SEED] [--out DIR] [--emg FILE.csv] "
           "[--assisted-start] [--max-episodes N] [--finetune-steps N] [--cql-weight W] "
           "[--return-steps M] [--evaluation-seconds S] [--start-check-angles N] [--no-png]]\n"
           "       fescycle simulate --setup FILE --pattern FILE --seconds T "
           "[--start-deg A] [--json] [--trace FILE.csv] [--cyclist PROFILE|SEED [--interval S]]\n"
           "       fescycle train [--setup FILE] [--muscles 2|3] [--seed N] [--beta B] "
           "[--max-episodes N] --out DIR\n"
           "       fescycle study robustness [--setups DIR] [--muscles 2|3|both] "
           "[--seed N] [--limit N] [--out FILE.json]\n"
           "       fescycle study sim-to-real [--setup FILE] [--muscles 2|3] [--seed N] [--beta B] "
           "[--finetune-beta B] [--riders N] [--first-rider N] [--finetune-steps N] [--cql-weight "
           "W] "
           "[--return-steps M] [--max-episodes N] [--assisted-start] [--seeds N,M,..] [--control] "
           "[--repeats N] [--start-check [--check-angles N]] [--ceiling N [--ceiling-same-widths] "
           "[--ceiling-reward]] "
           "[--out FILE.json]\n"
           "       fescycle emg --recording FILE.csv [--out FILE] [--name NAME] [--json]\n";
    return fes::app::kExitOk;
  }
  if (args.contains("--headless") || args.size() == 1) {
    // without a display (or with QT_QPA_PLATFORM=offscreen and no --gui) no arguments
    // run the main job headless, as before the wizard
    return fes::app::runHeadlessCommand(args);
  }
  std::cerr << "fescycle: unknown command '" << args.at(1).toStdString() << "' (try --help)\n";
  return fes::app::kExitInvalidInput;
}
