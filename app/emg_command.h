#pragma once
#include <QStringList>

namespace fes::app {
// `fescycle emg --recording FILE.csv [--out FILE] [--name NAME] [--json]`: the EMG-based
// pattern of an able-bodied cyclist's recording (engine/emg/README.md); writes the pattern
// (default ./pattern.json) and prints a summary, as JSON with --json.
int runEmgCommand(const QStringList& arguments);
}  // namespace fes::app
