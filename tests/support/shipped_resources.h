#pragma once
// The shipped default setup and pattern (resources/), for tests that ride them. A file
// that fails to load throws, which fails the calling test with the loader's message.
#include <stdexcept>
#include <string>
#include <utility>

#include "pattern/pattern.h"
#include "setup/setup.h"

namespace fes::testing {

// The paths are joined as literals: GCC 12 at -O3 warns falsely (-Warray-bounds) on an
// inlined std::string concatenation here.
inline Setup shippedDefaultSetup() {
  auto setup = loadSetup(FES_RESOURCES_DIR "/setups/default.json");
  if (!setup) throw std::runtime_error(setup.error());
  return std::move(setup).value();
}

inline Pattern shippedDefaultPattern() {
  auto pattern = loadPattern(FES_RESOURCES_DIR "/patterns/default.json");
  if (!pattern) throw std::runtime_error(pattern.error());
  return std::move(pattern).value();
}

}  // namespace fes::testing
