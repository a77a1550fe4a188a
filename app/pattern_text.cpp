#include "pattern_text.h"

#include <cstdio>

namespace fes::app {

std::string compactWindows(const Pattern& pattern) {
  std::string out;
  char buf[64];
  for (const auto& w : pattern.muscles) {
    const char* tag = w.muscle == MuscleGroup::quadriceps   ? "Q"
                      : w.muscle == MuscleGroup::hamstrings ? "H"
                                                            : "G";
    std::snprintf(buf, sizeof buf, "%s%.0f-%.0f ", tag, w.on_deg, w.off_deg);
    out += buf;
  }
  return out.empty() ? "-" : out;
}

std::string windowsText(const Pattern& pattern) {
  std::string out;
  char text[96];
  for (const auto& w : pattern.muscles) {
    std::snprintf(text, sizeof text, "%s%s %.1f-%.1f deg", out.empty() ? "" : ", ",
                  toString(w.muscle), w.on_deg, w.off_deg);
    out += text;
  }
  return out.empty() ? "(no stimulation)" : out;
}

}  // namespace fes::app
