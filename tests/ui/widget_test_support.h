#pragma once
// Shared by the widget tests (tests/ui/test_pattern_dial_widget.cpp, test_rig_view.cpp,
// test_charts.cpp): colour comparison, a dark palette, and screenshots for a person to
// look at: with FES_UI_SCREENSHOTS=DIR set, each test's screenshot function writes
// PNGs there (light, dark, 150 % font); without it, it is skipped.
#include <QApplication>
#include <QColor>
#include <QCoreApplication>
#include <QDir>
#include <QImage>
#include <QPalette>
#include <QWidget>
#include <cmath>
#include <cstdlib>

namespace fes::testing {

inline int colourDistance(const QColor& a, const QColor& b) {
  return std::abs(a.red() - b.red()) + std::abs(a.green() - b.green()) +
         std::abs(a.blue() - b.blue());
}

inline QPalette darkPalette() {
  QPalette p;
  const QColor window(0x2B, 0x2B, 0x2E), base(0x1E, 0x1E, 0x21), text(0xE8, 0xE8, 0xE8);
  p.setColor(QPalette::Window, window);
  p.setColor(QPalette::WindowText, text);
  p.setColor(QPalette::Base, base);
  p.setColor(QPalette::AlternateBase, window);
  p.setColor(QPalette::Text, text);
  p.setColor(QPalette::Button, window);
  p.setColor(QPalette::ButtonText, text);
  p.setColor(QPalette::Highlight, QColor(0x3D, 0x8E, 0xE0));
  p.setColor(QPalette::HighlightedText, Qt::white);
  p.setColor(QPalette::ToolTipBase, base);
  p.setColor(QPalette::ToolTipText, text);
  p.setColor(QPalette::PlaceholderText, QColor(0x9A, 0x9A, 0x9A));
  return p;
}

inline QString screenshotDir() {
  const char* dir = std::getenv("FES_UI_SCREENSHOTS");
  if (dir == nullptr || *dir == '\0') return {};
  QDir().mkpath(QString::fromLocal8Bit(dir));
  return QString::fromLocal8Bit(dir);
}

// `widget` grabbed in three looks: <name>-light.png, -dark.png, -font150.png.
template <typename Prepare>
void saveScreenshots(QWidget& widget, const QString& name, Prepare prepare) {
  const QString dir = screenshotDir();
  if (dir.isEmpty()) return;
  const QPalette light = QApplication::palette();
  const QFont font = QApplication::font();
  widget.resize(600, 600);
  widget.setPalette(light);
  widget.setFont(font);
  prepare();
  // layouts (QtCharts' among them) settle on the event loop
  const auto settle = [] {
    QCoreApplication::sendPostedEvents();
    QCoreApplication::processEvents();
  };
  settle();
  widget.grab().save(dir + u'/' + name + QStringLiteral("-light.png"));
  widget.setPalette(darkPalette());
  settle();
  widget.grab().save(dir + u'/' + name + QStringLiteral("-dark.png"));
  widget.setPalette(light);
  QFont big = font;
  big.setPointSizeF(font.pointSizeF() * 1.5);
  widget.setFont(big);
  settle();
  widget.grab().save(dir + u'/' + name + QStringLiteral("-font150.png"));
  widget.setFont(font);
}

}  // namespace fes::testing
