#pragma once
#include <QStringList>

namespace fes::app {

// fescycle study sim-to-real [--setup FILE] [--muscles 2|3] [--seed N] [--riders N]
//                            [--first-rider N] [--out FILE.json]
// The method's second phase over many seeded virtual cyclists: one model-based pattern
// (trained once), then per rider ten sessions, CQL and the 30-s evaluations; the table
// of model-based vs fine-tuned cadence on each rider and the gain.
int runSimToRealStudy(const QStringList& arguments);

}  // namespace fes::app
