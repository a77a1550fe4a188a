#pragma once
// A pattern's windows as text for terminal tables and summaries.
#include <string>

#include "pattern/pattern.h"

namespace fes::app {

// "Q283-84 H84-169 " (rounded degrees; "-" for no window), for tables.
std::string compactWindows(const Pattern& pattern);
// "quadriceps 282.6-84.0 deg, hamstrings 84.0-168.9 deg", for summaries.
std::string windowsText(const Pattern& pattern);

}  // namespace fes::app
