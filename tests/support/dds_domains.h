#pragma once
// The DDS domain ids of the tests that put programs on the loopback bus, one range per
// test file, disjoint, so that no two test processes of one ctest run (-j2 and up: each
// GoogleTest test is its own process) ever share a domain: within a file each test index
// has its own slot (the slot size is the file's number of indexes), and the pid only picks
// which block of the range (tests of other build trees on the same machine rarely meet).
// Ids stay in [1, 232]: 232 is the highest id Fast DDS maps to ports (devices/dds
// kMaxDdsDomain); 0, the programs' default, is left to real rigs.
#include <unistd.h>

#include <iterator>

namespace fes::testing {

struct DdsDomainRange {
  int first;           // lowest id
  int count;           // ids in the range
  int tests_per_slot;  // test indexes 0 .. tests_per_slot - 1
};

inline constexpr DdsDomainRange kStimBridgeDomains{1, 96, 8};     // test_stim_bridge
inline constexpr DdsDomainRange kForeignReaderDomains{97, 1, 1};  // test_dds_foreign_reader
inline constexpr DdsDomainRange kDdsStudyDomains{98, 2, 1};       // test_dds_study_headless
inline constexpr DdsDomainRange kBikeSimDomains{100, 110, 5};     // test_dds_bike_sim
inline constexpr DdsDomainRange kBusFaultsDomains{210, 20, 2};    // test_dds_bus_faults
inline constexpr DdsDomainRange kWizardDdsRigDomains{230, 3, 1};  // tests/ui/test_wizard_dds_rig

inline constexpr DdsDomainRange kAllDdsTestDomains[] = {kStimBridgeDomains, kForeignReaderDomains,
                                                        kDdsStudyDomains,   kBikeSimDomains,
                                                        kBusFaultsDomains,  kWizardDdsRigDomains};

constexpr bool disjointAndInPortRange(const DdsDomainRange* ranges, int n) {
  for (int i = 0; i < n; ++i) {
    const auto& a = ranges[i];
    if (a.first < 1 || a.first + a.count - 1 > 232 || a.count < a.tests_per_slot) return false;
    for (int j = i + 1; j < n; ++j) {
      const auto& b = ranges[j];
      if (a.first < b.first + b.count && b.first < a.first + a.count) return false;
    }
  }
  return true;
}
static_assert(disjointAndInPortRange(kAllDdsTestDomains,
                                     static_cast<int>(std::size(kAllDdsTestDomains))),
              "DDS test domains overlap");

// The domain of test `test_index` (< range.tests_per_slot) of a file in this process.
constexpr int ddsDomainFor(const DdsDomainRange& range, int test_index, int pid) {
  const int blocks = range.count / range.tests_per_slot;
  return range.first + pid % blocks * range.tests_per_slot + test_index;
}
inline int ddsDomainFor(const DdsDomainRange& range, int test_index = 0) {
  return ddsDomainFor(range, test_index, static_cast<int>(::getpid()));
}

}  // namespace fes::testing
