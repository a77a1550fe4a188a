#pragma once
// The studies' summaries of a list of figures: mean and median, 0 for an empty list.
#include <vector>

namespace fes::study {

double mean(const std::vector<double>& v);
double median(std::vector<double> v);

}  // namespace fes::study
