#pragma once
// Colours of the report's plots: the Okabe-Ito palette, distinguishable with the common
// colour-vision deficiencies and in greyscale print by lightness. Yellow (#F0E442) is left
// out: it vanishes on white.
#include <array>
#include <string>

#include "pattern/pattern.h"

namespace fes::plot {

inline constexpr std::array<const char*, 7> kSeriesColours = {
    "#0072B2",  // blue
    "#E69F00",  // orange
    "#009E73",  // bluish green
    "#D55E00",  // vermillion
    "#CC79A7",  // reddish purple
    "#56B4E9",  // sky blue
    "#000000",  // black
};

// Series i gets colour i mod 7; the second round is dashed so ten sessions stay apart.
inline std::string seriesColour(size_t index) {
  return kSeriesColours[index % kSeriesColours.size()];
}
inline bool seriesDashed(size_t index) { return index >= kSeriesColours.size(); }

// One fixed colour per muscle group, the same on every dial and chart.
inline std::string muscleColour(MuscleGroup group) {
  switch (group) {
    case MuscleGroup::quadriceps:
      return "#0072B2";
    case MuscleGroup::hamstrings:
      return "#E69F00";
    case MuscleGroup::gluteus_maximus:
      return "#009E73";
  }
  return "#000000";
}

inline constexpr const char* kInkColour = "#222222";   // text, axes
inline constexpr const char* kGridColour = "#E3E3E3";  // grid lines, dial tracks
inline constexpr const char* kRegionColour = "#999999";

}  // namespace fes::plot
