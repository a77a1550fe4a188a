#pragma once
// Patterns as the wizard shows them: a sentence per muscle, and the dial's input.
#include <QString>

#include "pattern/pattern.h"
#include "plot/pattern_dial.h"
#include "rl/pattern_extraction.h"

namespace fes::ui {

// "Quadriceps: on from 283° to 84° of the crank (right leg; the left leg half a turn
// later)" per window, one per line.
QString patternText(const Pattern& pattern);
// The pattern for a dial, with the learned policy's intensity band when given.
plot::DialPattern dialPattern(const QString& label, const Pattern& pattern,
                              const rl::ExtractedPattern* extracted = nullptr);

}  // namespace fes::ui
