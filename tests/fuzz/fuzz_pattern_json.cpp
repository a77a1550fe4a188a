// Fuzz target: the pattern file parser (fescycle.pattern/1 and /2,
// engine/pattern/pattern.h parsePattern, what loadPattern runs on a file's text). A
// pattern it accepts must validate, give intensities in [0, 1] on both legs at every
// crank angle, and survive toJson -> parsePattern unchanged.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <string>

#include "fuzz_check.h"
#include "pattern/pattern.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const fes::Result<fes::Pattern> parsed = fes::parsePattern(text, "fuzz.json");
  if (!parsed) {
    fes::fuzz::check(!parsed.error().empty(), "a refused pattern has a message");
    return 0;
  }
  const fes::Pattern& pattern = parsed.value();
  const std::string problem = fes::validatePattern(pattern, "fuzz.json");
  fes::fuzz::check(problem.empty(), "a parsed pattern validates",
                   [&] { return std::string(problem); });
  // every 5 degrees and at each window's edges (where the ramps start and end)
  auto checkAt = [&](double crank_deg) {
    const double crank_rad = crank_deg * std::numbers::pi / 180.0;
    for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
      for (const fes::Leg leg : {fes::Leg::right, fes::Leg::left}) {
        const double i = pattern.intensity(leg, static_cast<fes::MuscleGroup>(g), crank_rad);
        fes::fuzz::check(
            std::isfinite(i) && i >= 0.0 && i <= 1.0, "intensity in [0, 1] at every crank angle",
            [&] { return std::string(std::to_string(crank_deg) + " deg: " + std::to_string(i)); });
      }
    }
  };
  for (int a = -360; a <= 720; a += 5) checkAt(a);
  for (const auto* windows : {&pattern.muscles, &pattern.left_muscles}) {
    for (const fes::StimulationWindow& w : *windows) {
      for (const double edge : {w.on_deg, w.off_deg}) {
        checkAt(edge);
        checkAt(edge + 1e-9);
        checkAt(edge - 1e-9);
      }
    }
  }
  const std::string json = fes::toJson(pattern);
  const fes::Result<fes::Pattern> again = fes::parsePattern(json, "fuzz-again.json");
  fes::fuzz::check(again.ok(), "toJson of a parsed pattern parses",
                   [&] { return std::string(again.ok() ? "" : again.error()); });
  fes::fuzz::check(again.value() == pattern, "toJson -> parsePattern gives the same pattern",
                   [&] { return std::string(json); });
  return 0;
}
