#include "cli_input.h"

#include <cmath>
#include <iostream>

#include "exit_codes.h"
#include "resource_paths.h"

namespace fes::app {

QCommandLineOption setupOption() {
  return {"setup", "Setup file (fescycle.setup/1).", "FILE",
          QString::fromStdString(defaultSetupPath())};
}

QCommandLineOption patternOption() {
  return {"pattern", "Pattern file (fescycle.pattern/1 or /2).", "FILE",
          QString::fromStdString(defaultPatternPath())};
}

QCommandLineOption musclesOption() {
  return {"muscles", "2 (quadriceps, hamstrings) or 3 (+ gluteus maximus).", "N", "2"};
}

QCommandLineOption seedOption() { return {"seed", "Random seed, 0-2^53.", "N", "1"}; }

std::string parseMuscles(const QString& text, int* muscles) {
  bool ok = false;
  const int n = text.toInt(&ok);
  if (!ok || (n != 2 && n != 3)) {
    return "--muscles = " + text.toStdString() + " is not allowed; use 2 or 3";
  }
  *muscles = n;
  return {};
}

std::string parseSeed(const QString& text, std::uint64_t* seed) {
  bool ok = false;
  const qulonglong n = text.toULongLong(&ok);
  if (!ok || n > (1ull << 53)) {
    return "--seed = " + text.toStdString() + " is outside the allowed range [0, 2^53]";
  }
  *seed = n;
  return {};
}

int reportInvalidInput(const char* command, const std::string& message) {
  std::cerr << "fescycle " << command << ": " << message << "\n";
  return kExitInvalidInput;
}

bool parseBoundedNumber(const QString& text, double lo, double hi, double* out) {
  bool ok = false;
  const double v = text.toDouble(&ok);
  if (!ok || !std::isfinite(v) || v < lo || v > hi) return false;
  *out = v;
  return true;
}

bool parseBoundedInteger(const QString& text, int lo, int hi, int* out) {
  double v = 0.0;
  if (!parseBoundedNumber(text, lo, hi, &v) || v != std::floor(v)) return false;
  *out = static_cast<int>(v);
  return true;
}

}  // namespace fes::app
