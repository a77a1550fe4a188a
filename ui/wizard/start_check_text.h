#pragma once
// The start check (pipeline/start_check.h) as the Compare page and the printed report show
// it: the angles in words and the rides as a table of each pattern's cadence.
#include <QString>
#include <vector>

#include "pipeline/start_check.h"

namespace fes::ui {

// "60°, 180° and 300°"
QString anglesText(const std::vector<double>& angles);
// An HTML table: per check angle, each pattern's cadence or "did not start".
QString startCheckTable(const pipeline::StartCheck& check, const QString& table_attributes);
// The Compare page's account, for the rider: a heading, the table, then what the rides mean
// for the recommendation (ruled out, neither started, a start rescue, or no start lost).
QString startCheckForRider(const pipeline::StartCheck& check);

}  // namespace fes::ui
