// Fuzz target: the setup file parser (fescycle.setup/1, engine/setup/setup.h parseSetup,
// what loadSetup runs on a file's text). A setup it accepts must validate and survive
// toJson -> parseSetup unchanged.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_check.h"
#include "setup/setup.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const fes::Result<fes::Setup> parsed = fes::parseSetup(text, "fuzz.json");
  if (!parsed) {
    fes::fuzz::check(!parsed.error().empty(), "a refused setup has a message");
    return 0;
  }
  const fes::Setup& setup = parsed.value();
  const std::string problem = fes::validateSetup(setup, "fuzz.json");
  fes::fuzz::check(problem.empty(), "a parsed setup validates",
                   [&] { return std::string(problem); });
  const std::string json = fes::toJson(setup);
  const fes::Result<fes::Setup> again = fes::parseSetup(json, "fuzz-again.json");
  fes::fuzz::check(again.ok(), "toJson of a parsed setup parses",
                   [&] { return std::string(again.ok() ? "" : again.error()); });
  fes::fuzz::check(again.value() == setup, "toJson -> parseSetup gives the same setup",
                   [&] { return std::string(json); });
  return 0;
}
