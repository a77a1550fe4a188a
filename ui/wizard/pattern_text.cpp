#include "wizard/pattern_text.h"

#include <QCoreApplication>
#include <cmath>

#include "wizard/wizard_page.h"

namespace fes::ui {

QString patternText(const Pattern& pattern) {
  QStringList lines;
  for (const StimulationWindow& w : pattern.muscles) {
    lines << QCoreApplication::translate("fes::ui::PatternText",
                                         "%1: on from %2° to %3° of the crank")
                 .arg(muscleName(w.muscle))
                 .arg(std::lround(w.on_deg))
                 .arg(std::lround(w.off_deg) % 360);
  }
  if (lines.isEmpty()) {
    return QCoreApplication::translate("fes::ui::PatternText", "No muscle is stimulated.");
  }
  lines << QCoreApplication::translate(
      "fes::ui::PatternText",
      "(right leg; 0° = right pedal at the top; the left leg half a turn later)");
  return lines.join('\n');
}

plot::DialPattern dialPattern(const QString& label, const Pattern& pattern,
                              const rl::ExtractedPattern* extracted) {
  plot::DialPattern d;
  d.label = label.toStdString();
  d.pattern = pattern;
  if (extracted) {
    for (size_t m = 0; m < d.policy_curve.size() && m < extracted->curve.intensity.size(); ++m) {
      d.policy_curve[m] = extracted->curve.intensity[m];
    }
  }
  return d;
}

}  // namespace fes::ui
