#pragma once
// `fescycle --therapist [--projects DIR] [PROJECT...]`: the therapist's workspace.
// A PROJECT is a project file (*.fescycle, fescycle.db) or a folder holding fescycle.db
// (what `--headless --out DIR` writes); the first one is opened.
#include <QStringList>

namespace fes::ui {

// True when the arguments ask for the workspace.
bool wantsTherapist(const QStringList& arguments);
// Before any QApplication exists: --help (usage on stdout, 0) or no display to open a window
// on (a message naming DISPLAY / QT_QPA_PLATFORM, 2); -1 when the workspace may start.
int therapistRefusal(const QStringList& arguments);
// Runs it under the running QApplication (creates none). Exit code.
int runTherapist(const QStringList& arguments);
// A PROJECT argument as a file path (folder -> folder/fescycle.db).
QString projectFileOf(const QString& argument);

}  // namespace fes::ui
