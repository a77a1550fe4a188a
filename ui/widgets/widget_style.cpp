#include "widgets/widget_style.h"

#include <QCoreApplication>
#include <algorithm>

#include "plot/palette.h"

namespace fes::ui {

QColor muscleQColor(MuscleGroup group) {
  return QColor(QString::fromStdString(plot::muscleColour(group)));
}

QColor seriesQColor(size_t index) {
  return QColor(QString::fromStdString(plot::seriesColour(index)));
}

QColor mix(const QColor& a, const QColor& b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  const auto lerp = [t](float x, float y) { return static_cast<float>(x + (y - x) * t); };
  QColor c;
  c.setRgbF(lerp(a.redF(), b.redF()), lerp(a.greenF(), b.greenF()), lerp(a.blueF(), b.blueF()),
            a.alphaF());
  return c;
}

QFont smallFont(const QFont& font) {
  QFont f = font;
  if (font.pointSizeF() > 0) {
    f.setPointSizeF(std::max(7.0, font.pointSizeF() * 0.9));
  } else if (font.pixelSize() > 0) {
    f.setPixelSize(std::max(9, static_cast<int>(font.pixelSize() * 0.9)));
  }
  return f;
}

QString muscleDisplayName(MuscleGroup group) {
  switch (group) {
    case MuscleGroup::quadriceps:
      return QCoreApplication::translate("fes::ui::Muscles", "quadriceps");
    case MuscleGroup::hamstrings:
      return QCoreApplication::translate("fes::ui::Muscles", "hamstrings");
    case MuscleGroup::gluteus_maximus:
      return QCoreApplication::translate("fes::ui::Muscles", "gluteus maximus");
  }
  return {};
}

}  // namespace fes::ui
