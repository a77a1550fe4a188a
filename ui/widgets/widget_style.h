#pragma once
// Small helpers shared by the widgets: the engine's palette as QColor (so a dial on
// screen and the SVG dial of the report agree), colour mixing for light and dark
// palettes, the small font of labels, and muscle names for display (translated).
#include <QColor>
#include <QFont>
#include <QString>

#include "pattern/pattern.h"

namespace fes::ui {

// plot::muscleColour(group) as a QColor.
QColor muscleQColor(MuscleGroup group);
// plot::seriesColour(index) as a QColor.
QColor seriesQColor(size_t index);
// `a` moved towards `b` by `t` in [0, 1] (0: a, 1: b), alpha of `a`.
QColor mix(const QColor& a, const QColor& b, double t);
// The font of tick labels and notes: 90 % of `font`, never below 7 pt.
QFont smallFont(const QFont& font);
// "quadriceps", "hamstrings", "gluteus maximus" (translated).
QString muscleDisplayName(MuscleGroup group);

}  // namespace fes::ui
