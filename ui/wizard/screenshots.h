#pragma once
// `fescycle --gui --screenshots DIR`: a rehearsal rider ("Alex") walked through every page
// of the real wizard on the reduced budget with the virtual cyclist, each page saved as
// DIR/NN-page.png (works offscreen: QT_QPA_PLATFORM=offscreen). The projects go to
// DIR/projects unless --projects says otherwise; the exports to DIR/export.
#include <QString>
#include <functional>

#include "wizard/wizard_config.h"

namespace fes::ui {

int captureScreenshots(const QString& dir, WizardConfig options);

// Processes events until `done()` or `timeout_ms` passes; false on timeout.
bool waitFor(const std::function<bool()>& done, int timeout_ms);

}  // namespace fes::ui
