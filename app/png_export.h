#pragma once
// SVG text from the engine's plots (engine/plot) to PNG files, rendered with Qt SVG.
// Qt draws text only under a QGuiApplication: writePng uses the running one, or, when
// the process has no Qt application at all, a temporary one on the offscreen platform.
// Under a plain QCoreApplication (which cannot be replaced while it lives) it returns an
// error; main() therefore creates its application with createApplication().
#include <QCoreApplication>
#include <memory>
#include <string>

namespace fes::app {

inline constexpr int kMinPngWidthPx = 16;
inline constexpr int kMaxPngWidthPx = 8192;

// Renders `svg` at `width_px` (height from the SVG's aspect ratio) on white and writes
// `path` atomically (temporary file in the same folder, then rename). Returns an empty
// string on success, otherwise the reason.
std::string writePng(const std::string& svg, const std::string& path, int width_px);

// The application object for main(): a QGuiApplication when `needs_png` (on the offscreen
// platform unless QT_QPA_PLATFORM says otherwise, so no display is needed), else a
// QCoreApplication. argc/argv must outlive it, as for any Qt application.
std::unique_ptr<QCoreApplication> createApplication(int& argc, char** argv, bool needs_png);

// Called first in main(): Qt's "XDG_RUNTIME_DIR not set" warning (root on a CI machine, a
// service; Qt then uses a folder of its own) is dropped, so a refused input's message is
// the one line on stderr. Every other Qt message still goes to the previous handler.
void dropRuntimeDirWarnings();

}  // namespace fes::app
