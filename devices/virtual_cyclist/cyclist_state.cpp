// VirtualCyclist::saveState / restoreState: what carries from one session to the next,
// as text with every double as its IEEE-754 bits, so a restored cyclist rides on to the bit.
#include <bit>
#include <cstdint>
#include <sstream>

#include "virtual_cyclist/virtual_cyclist.h"

namespace fes::devices {

namespace {

constexpr const char* kFormat = "fescycle.virtual-cyclist-state/1";

void putDouble(std::ostream& out, double value) {
  out << ' ' << std::hex << std::bit_cast<std::uint64_t>(value) << std::dec;
}

bool getDouble(std::istream& in, double* value) {
  std::uint64_t bits = 0;
  if (!(in >> std::hex >> bits >> std::dec)) return false;
  *value = std::bit_cast<double>(bits);
  return true;
}

}  // namespace

std::string VirtualCyclist::saveState() const {
  std::ostringstream out;
  out << kFormat << "\nfitness";
  for (const double mu : fitness_) putDouble(out, mu);
  out << "\nfailures";
  for (const double t : {stale_from_s_, link_lost_from_s_, stall_from_s_}) putDouble(out, t);
  out << "\nnoise_rng " << noise_rng_ << "\n";
  return out.str();
}

bool VirtualCyclist::restoreState(const std::string& state) {
  std::istringstream in(state);
  std::string format, word;
  if (!std::getline(in, format) || format != kFormat) return false;
  std::array<double, session::kStimulationChannels> fitness{};
  if (!(in >> word) || word != "fitness") return false;
  for (double& mu : fitness) {
    if (!getDouble(in, &mu) || !(mu > 0.0 && mu <= 1.0)) return false;
  }
  std::array<double, 3> failures{};
  if (!(in >> word) || word != "failures") return false;
  for (double& t : failures) {
    if (!getDouble(in, &t)) return false;
  }
  std::mt19937_64 rng;
  if (!(in >> word) || word != "noise_rng" || !(in >> rng)) return false;
  fitness_ = fitness;
  stale_from_s_ = failures[0];
  link_lost_from_s_ = failures[1];
  stall_from_s_ = failures[2];
  noise_rng_ = rng;
  return true;
}

}  // namespace fes::devices
