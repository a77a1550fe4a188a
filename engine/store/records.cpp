#include "store/records.h"

#include <array>
#include <utility>

namespace fes::store {

namespace {

template <class Enum, std::size_t N>
std::optional<Enum> fromString(const std::array<std::pair<Enum, const char*>, N>& names,
                               const std::string& text) {
  for (const auto& [value, name] : names) {
    if (text == name) return value;
  }
  return std::nullopt;
}

template <class Enum, std::size_t N>
const char* nameOf(const std::array<std::pair<Enum, const char*>, N>& names, Enum value) {
  for (const auto& [candidate, name] : names) {
    if (candidate == value) return name;
  }
  return "?";
}

// the spellings the schema's CHECK constraints allow
constexpr std::array<std::pair<PatternOrigin, const char*>, 6> kOrigins = {{
    {PatternOrigin::default_pattern, "default"},
    {PatternOrigin::model_based, "model_based"},
    {PatternOrigin::session_variant, "session_variant"},
    {PatternOrigin::fine_tuned, "fine_tuned"},
    {PatternOrigin::emg, "emg"},
    {PatternOrigin::manual, "manual"},
}};
constexpr std::array<std::pair<TrainingKind, const char*>, 2> kTrainingKinds = {{
    {TrainingKind::sac, "sac"},
    {TrainingKind::cql, "cql"},
}};
constexpr std::array<std::pair<SessionKind, const char*>, 3> kSessionKinds = {{
    {SessionKind::adjustment, "adjustment"},
    {SessionKind::evaluation, "evaluation"},
    {SessionKind::start_check, "start_check"},
}};

}  // namespace

const char* toString(PatternOrigin origin) { return nameOf(kOrigins, origin); }
std::optional<PatternOrigin> patternOriginFromString(const std::string& text) {
  return fromString(kOrigins, text);
}
const char* toString(TrainingKind kind) { return nameOf(kTrainingKinds, kind); }
std::optional<TrainingKind> trainingKindFromString(const std::string& text) {
  return fromString(kTrainingKinds, text);
}
const char* toString(SessionKind kind) { return nameOf(kSessionKinds, kind); }
std::optional<SessionKind> sessionKindFromString(const std::string& text) {
  return fromString(kSessionKinds, text);
}
const char* toString(Leg leg) { return leg == Leg::right ? "right" : "left"; }

}  // namespace fes::store
