#pragma once
// The GUI side of `fescycle`: whether the wizard should open, and running it.
//   fescycle                     the wizard when a display exists, else --headless
//   fescycle --gui [--projects DIR] [--test-budget] [--seed N] [--screenshots DIR]
#include <QStringList>

namespace fes::ui {

// A display to open a window on: DISPLAY or WAYLAND_DISPLAY set and QT_QPA_PLATFORM not
// "offscreen" / "minimal".
bool displayAvailable();
// The options only the wizard takes (anything else means a command-line run).
bool isGuiOption(const QString& argument);
// True for `--gui`, or for no arguments but GUI options when a display exists.
bool wantsGui(const QStringList& arguments);
// Runs the wizard under the running QApplication (creates none). Exit code.
// `resources_dir`: the shipped resources (the device bus's default profile).
int runWizard(const QStringList& arguments, const QString& resources_dir = {});

}  // namespace fes::ui
