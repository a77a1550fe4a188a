#include "png_export.h"

#include <QByteArray>
#include <QGuiApplication>
#include <QImage>
#include <QPainter>
#include <QSaveFile>
#include <QString>
#include <QSvgRenderer>
#include <cmath>
#include <cstdio>
#include <optional>

namespace fes::app {

namespace {

// Qt warns on stderr when XDG_RUNTIME_DIR is unset (root on a CI machine, a service) and
// uses a folder of its own: a line that would stand before every message of the command,
// the one line a refused input gets among them. Only that warning is dropped.
QtMessageHandler previous_handler = nullptr;
void dropRuntimeDirWarning(QtMsgType type, const QMessageLogContext& context,
                           const QString& message) {
  if (message.startsWith(QStringLiteral("QStandardPaths: XDG_RUNTIME_DIR not set"))) return;
  if (previous_handler != nullptr) {
    previous_handler(type, context, message);
  } else {
    std::fprintf(stderr, "%s\n", qPrintable(qFormatLogMessage(type, context, message)));
  }
}

std::string renderAndSave(const std::string& svg, const std::string& path, int width_px) {
  QSvgRenderer renderer(QByteArray::fromStdString(svg));
  if (!renderer.isValid()) return path + ": the SVG could not be parsed by Qt SVG";
  const QRectF box = renderer.viewBoxF();
  if (box.width() <= 0.0 || box.height() <= 0.0) return path + ": the SVG has an empty viewBox";
  const double height = std::round(width_px * box.height() / box.width());
  if (height < 1.0 || height > kMaxPngWidthPx) {
    return path + ": height " + std::to_string(static_cast<long long>(height)) +
           " px (from the SVG's aspect ratio) is outside [1, " + std::to_string(kMaxPngWidthPx) +
           "]";
  }
  QImage image(width_px, static_cast<int>(height), QImage::Format_ARGB32_Premultiplied);
  if (image.isNull()) return path + ": cannot allocate the image";
  image.fill(Qt::white);
  {
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    painter.setRenderHint(QPainter::TextAntialiasing);
    renderer.render(&painter, QRectF(0.0, 0.0, width_px, height));
  }
  // QSaveFile writes a temporary file next to `path` and renames it on commit()
  QSaveFile file(QString::fromStdString(path));
  if (!file.open(QIODevice::WriteOnly)) {
    return path + ": cannot write (" + file.errorString().toStdString() + ")";
  }
  if (!image.save(&file, "PNG")) {
    file.cancelWriting();
    return path + ": PNG encoding failed";
  }
  if (!file.commit())
    return path + ": cannot replace file (" + file.errorString().toStdString() + ")";
  return {};
}

}  // namespace

std::string writePng(const std::string& svg, const std::string& path, int width_px) {
  if (width_px < kMinPngWidthPx || width_px > kMaxPngWidthPx) {
    return path + ": width_px = " + std::to_string(width_px) + " is outside [" +
           std::to_string(kMinPngWidthPx) + ", " + std::to_string(kMaxPngWidthPx) + "]";
  }
  if (qobject_cast<QGuiApplication*>(QCoreApplication::instance()) != nullptr) {
    return renderAndSave(svg, path, width_px);
  }
  if (QCoreApplication::instance() != nullptr) {
    return path +
           ": PNG export needs a QGuiApplication (text rendering), but this process "
           "runs a QCoreApplication; create it with fes::app::createApplication";
  }
  // no Qt application at all (tests, tools): a temporary one, never needing a display
  int argc = 3;
  char arg0[] = "fescycle";
  char arg1[] = "-platform";
  char arg2[] = "offscreen";
  char* argv[] = {arg0, arg1, arg2, nullptr};
  QGuiApplication temporary(argc, argv);
  return renderAndSave(svg, path, width_px);
}

void dropRuntimeDirWarnings() { previous_handler = qInstallMessageHandler(dropRuntimeDirWarning); }

std::unique_ptr<QCoreApplication> createApplication(int& argc, char** argv, bool needs_png) {
  if (!needs_png) return std::make_unique<QCoreApplication>(argc, argv);
  // headless commands must not need a display; an explicit choice is respected
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  return std::make_unique<QGuiApplication>(argc, argv);
}

}  // namespace fes::app
