#include "therapist/therapist_main.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <iostream>

#include "project/rider_project.h"
#include "therapist/therapist_window.h"
#include "wizard/gui_main.h"

namespace fes::ui {

bool wantsTherapist(const QStringList& arguments) {
  return arguments.contains(QStringLiteral("--therapist"));
}

QString projectFileOf(const QString& argument) {
  const QFileInfo info(argument);
  if (info.isDir()) return QDir(argument).filePath(QStringLiteral("fescycle.db"));
  return argument;
}

namespace {

constexpr const char* kUsage =
    "usage: fescycle --therapist [--projects DIR] [PROJECT...]\n"
    "  The therapist's workspace: review, compare, adjust and approve a rider's\n"
    "  stimulation patterns. PROJECT: a project file or a --headless --out folder\n"
    "  (its fescycle.db); the first one is opened. --projects DIR also lists the\n"
    "  *.fescycle projects of DIR.\n";

}  // namespace

int therapistRefusal(const QStringList& arguments) {
  if (arguments.contains(QStringLiteral("--help")) || arguments.contains(QStringLiteral("-h"))) {
    std::cout << kUsage;
    return 0;
  }
  if (!displayAvailable() && qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) {
    std::cerr << "fescycle: --therapist opens a window and needs a display (DISPLAY or "
                 "WAYLAND_DISPLAY; QT_QPA_PLATFORM=offscreen for a test)\n";
    return 2;
  }
  return -1;
}

int runTherapist(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription(
      QCoreApplication::translate("fes::ui::Therapist",
                                  "The therapist's workspace: review, compare, adjust and "
                                  "approve a rider's stimulation patterns."));
  parser.addHelpOption();
  const QCommandLineOption therapist("therapist", "Open the therapist's workspace.");
  const QCommandLineOption projects("projects", "Also list the projects (*.fescycle) in DIR.",
                                    "DIR");
  parser.addOption(therapist);
  parser.addOption(projects);
  parser.addPositionalArgument("PROJECT", "Project files or --headless output folders.",
                               "[PROJECT...]");
  if (!parser.parse(arguments)) {
    std::cerr << "fescycle: --therapist: " << parser.errorText().toStdString() << "\n";
    return 2;
  }
  QStringList files;
  for (const QString& p : parser.positionalArguments()) {
    const QString file = projectFileOf(p);
    if (!QFileInfo::exists(file)) {
      std::cerr << "fescycle: --therapist: no project at " << file.toStdString() << "\n";
      return 2;
    }
    // a file given on the command line that is no usable project: one line and exit 2, as
    // for every other command, before a window opens
    if (auto opened = project::RiderProject::open(file.toStdString()); !opened) {
      std::cerr << "fescycle: --therapist: " << opened.error() << "\n";
      return 2;
    }
    files << file;
  }
  if (parser.isSet(projects)) {
    for (const auto& summary : project::listProjects(parser.value(projects).toStdString())) {
      files << QString::fromStdString(summary.path);
    }
  }
  TherapistWindow window;
  window.addProjects(files);
  if (!parser.positionalArguments().isEmpty()) window.openProject(files.front());
  window.show();
  return QApplication::exec();
}

}  // namespace fes::ui
