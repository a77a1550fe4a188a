#pragma once
// The EMG-based pattern: when do an able-bodied cyclist's muscles fire over the crank
// revolution? Per channel: envelope (emg_envelope.h), normalised to the peak of its
// revolution-averaged profile; bursts detected above a low threshold; in each revolution
// (cut in the middle of the channel's quiet arc) the ON and OFF angles of the burst: found
// where the power crosses half of that revolution's own burst level, refined by an area
// (equivalent sharp step) estimate; circular means over the revolutions. A left channel contributes
// its angles rotated by -180 deg to the right-leg window. Method and every constant: README.md
// beside this file.
#include <string>
#include <vector>

#include "core/result.h"
#include "emg/circular_stats.h"
#include "emg/emg_envelope.h"
#include "emg/emg_recording.h"
#include "pattern/pattern.h"

namespace fes::emg {

struct EmgPatternOptions {
  EnvelopeOptions envelope;
  double detection_fraction = 0.25;  // burst detection: of the profile's rest -> peak power
  double edge_fraction = 0.5;        // edge located where the power crosses this fraction of the
                                     // revolution's rest -> burst range, then refined by areas
  double edge_area_halfwidth_windows = 1.0;  // the area refinement spans +- this many RMS windows
  int profile_bins = 72;                     // 5 deg bins of the revolution-averaged envelope
  double rest_quantile = 0.1;                // rest = this quantile of the profile bins
  double min_peak_to_rest = 4.0;             // peak / rest power (2x in RMS) for a burst to exist
  double merge_gap_s = 0.100;                // ON runs closer than this are one burst
  double min_burst_s = 0.050;                // shorter bursts (after merging) are noise
  int min_bursts = kMinCompleteRevolutions - 1;  // revolutions with a burst a channel needs
  double angle_step_deg = 0.1;                   // pattern angles are rounded to this
  std::string name = "emg-based";                // the pattern's name
};

// One EMG column.
struct ChannelActivity {
  std::string channel;  // the column name, "<group>_<side>"
  MuscleGroup muscle = MuscleGroup::quadriceps;
  Side side = Side::right;
  bool used = false;
  std::string reason;            // why it is not used
  double peak_rms = 0.0;         // peak of the revolution-averaged envelope (recording unit)
  double rest_level = 0.0;       // rest RMS / peak RMS
  double detection_level = 0.0;  // burst detection threshold RMS / peak RMS
  double edge_level = 0.0;       // mean over revolutions of the edge threshold RMS / peak RMS
  // per used revolution, already in the right-leg convention (left channels -180 deg)
  std::vector<double> on_deg, off_deg;
  CircularSummary on, off;  // over those revolutions
};

// One window of the pattern, pooled over the group's used channels.
struct GroupActivity {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  std::vector<std::string> channels;  // the used channels it pools
  int revolutions = 0;                // bursts pooled (right + left)
  CircularSummary on, off;
};

struct EmgPatternResult {
  Pattern pattern;
  std::vector<ChannelActivity> channels;  // in column order
  std::vector<GroupActivity> groups;      // in the pattern's window order
  double revolutions = 0.0;               // of the crank over the recording
  double mean_cadence_rpm = 0.0;
};

// Error (naming the file) when the options are invalid or no channel shows a burst; a
// channel without one is reported and left out (its muscle is not stimulated).
Result<EmgPatternResult> emgPattern(const EmgRecording& recording,
                                    const EmgPatternOptions& options = {});

}  // namespace fes::emg
