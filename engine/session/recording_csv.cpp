#include "session/recording_csv.h"

#include <cstdio>

namespace fes::session {

std::string toCsv(const Recording& recording) {
  std::string out =
      "time_s,crank_angle_deg,cadence_rpm,quadriceps_right,hamstrings_right,"
      "gluteus_maximus_right,quadriceps_left,hamstrings_left,gluteus_maximus_left,assisted,"
      "start_up\n";
  char line[256];
  for (const RecordingSample& s : recording.samples) {
    std::snprintf(line, sizeof line, "%.3f,%.2f,%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%d,%d\n",
                  s.time_s, s.crank_angle_deg, s.cadence_rpm, s.stimulation_right[0],
                  s.stimulation_right[1], s.stimulation_right[2], s.stimulation_left[0],
                  s.stimulation_left[1], s.stimulation_left[2], s.assisted ? 1 : 0,
                  s.start_up ? 1 : 0);
    out += line;
  }
  return out;
}

}  // namespace fes::session
