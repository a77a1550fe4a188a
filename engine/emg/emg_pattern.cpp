// Envelope -> threshold -> bursts -> ON/OFF angles per revolution -> circular means.
#include "emg/emg_pattern.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/json_input.h"

namespace fes::emg {
namespace {

using json_input::formatNumber;

// A run of samples [first, last] whose envelope power is at or above the threshold.
struct Run {
  std::size_t first = 0, last = 0;
};

struct Profile {
  std::vector<double> bin_power;  // mean power per crank-angle bin; NaN for an empty bin
  double rest_power = 0.0, peak_power = 0.0;
};

// The revolution-averaged envelope power per crank-angle bin.
Profile powerProfile(const std::vector<double>& power, const std::vector<double>& crank_deg,
                     int bins, double rest_quantile) {
  std::vector<double> sum(static_cast<std::size_t>(bins), 0.0);
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  const double width = 360.0 / bins;
  for (std::size_t i = 0; i < power.size(); ++i) {
    const auto bin = std::min(static_cast<std::size_t>(crank_deg[i] / width), sum.size() - 1);
    sum[bin] += power[i];
    ++count[bin];
  }
  Profile profile;
  std::vector<double> sorted;
  for (std::size_t b = 0; b < sum.size(); ++b) {
    // an empty bin happens only at cadences far above any pedalling
    profile.bin_power.push_back(count[b] > 0 ? sum[b] / count[b] : NAN);
    if (count[b] > 0) sorted.push_back(profile.bin_power.back());
  }
  std::sort(sorted.begin(), sorted.end());
  const auto rest_index =
      static_cast<std::size_t>(std::lround(rest_quantile * static_cast<double>(sorted.size() - 1)));
  profile.rest_power = sorted[rest_index];
  profile.peak_power = sorted.back();
  return profile;
}

// Where revolutions are cut: the middle of the longest arc of bins whose power is below
// `level` (circularly), so a burst and its jitter never straddle the cut.
double quietArcCentreDeg(const Profile& profile, double level) {
  const std::size_t bins = profile.bin_power.size();
  const auto quiet = [&](std::size_t b) { return !(profile.bin_power[b % bins] >= level); };
  std::size_t best_start = 0, best_length = 0;
  for (std::size_t start = 0; start < bins; ++start) {
    if (!quiet(start) || quiet(start + bins - 1)) continue;  // arcs start after a loud bin
    std::size_t length = 0;
    while (length < bins && quiet(start + length)) ++length;
    if (length > best_length) best_start = start, best_length = length;
  }
  const double width = 360.0 / static_cast<double>(bins);
  if (best_length == 0) {  // no loud bin: cut at the quietest one
    const auto quietest = std::min_element(profile.bin_power.begin(), profile.bin_power.end());
    return (static_cast<double>(quietest - profile.bin_power.begin()) + 0.5) * width;
  }
  return wrapDegrees((static_cast<double>(best_start) + static_cast<double>(best_length) / 2.0) *
                     width);
}

std::vector<Run> runsAbove(const std::vector<double>& power, double threshold) {
  std::vector<Run> runs;
  for (std::size_t i = 0; i < power.size(); ++i) {
    if (power[i] < threshold) continue;
    if (!runs.empty() && runs.back().last + 1 == i) {
      runs.back().last = i;
    } else {
      runs.push_back({i, i});
    }
  }
  return runs;
}

std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// Index of the first sample whose unwrapped angle reaches `deg`. `reach` is the running
// maximum of the angle: non-decreasing even when sensor noise steps the crank back.
std::size_t firstReaching(const std::vector<double>& reach, double deg) {
  return static_cast<std::size_t>(std::lower_bound(reach.begin(), reach.end(), deg) -
                                  reach.begin());
}

// Refines an edge of a burst near sample c: over [c - m, c + m] the area between the
// power and the level it rises to (or falls from), divided by the step height `high - low`,
// is the time from the interval's start to the edge of an equivalent sharp step. Linear in
// the power, so unlike a threshold crossing it is not biased by the skewed (chi-square)
// distribution of a noisy envelope. Returns the unwrapped crank angle at that time.
double areaEdge(const std::vector<double>& power, const std::vector<double>& time,
                const std::vector<double>& angle, std::size_t c, std::size_t m, double low,
                double high, bool rising) {
  const std::size_t a = c >= m ? c - m : 0;
  const std::size_t b = std::min(power.size() - 1, c + m);
  double area = 0.0;
  for (std::size_t i = a; i < b; ++i) {
    const double left = rising ? high - power[i] : power[i] - low;
    const double right = rising ? high - power[i + 1] : power[i + 1] - low;
    area += 0.5 * (left + right) * (time[i + 1] - time[i]);  // trapezoids
  }
  const double t = std::clamp(time[a] + area / (high - low), time[a], time[b]);
  std::size_t j = a;
  while (j + 1 < b && time[j + 1] <= t) ++j;
  const double f = (t - time[j]) / (time[j + 1] - time[j]);
  return angle[j] + f * (angle[j + 1] - angle[j]);
}

ChannelActivity analyseChannel(const EmgRecording& recording, const EmgChannel& channel,
                               const IirFilter& filter, const EmgPatternOptions& options) {
  ChannelActivity activity;
  activity.channel = channel.name();
  activity.muscle = channel.muscle;
  activity.side = channel.side;
  const std::vector<double>& time = recording.time_s;
  const std::vector<double>& angle = recording.crank_unwrapped_deg;
  const std::size_t n = time.size();

  // envelope power, normalised so the revolution-averaged profile peaks at 1
  const std::vector<double> envelope = emgEnvelope(filter, options.envelope, channel.samples);
  std::vector<double> power(n);
  for (std::size_t i = 0; i < n; ++i) power[i] = envelope[i] * envelope[i];
  const Profile raw =
      powerProfile(power, recording.crank_angle_deg, options.profile_bins, options.rest_quantile);
  activity.peak_rms = std::sqrt(raw.peak_power);
  if (!(raw.peak_power > 0.0)) {
    activity.reason = "the signal is constant (no EMG)";
    return activity;
  }
  for (double& p : power) p /= raw.peak_power;
  const double rest = raw.rest_power / raw.peak_power;
  activity.rest_level = std::sqrt(rest);
  if (1.0 < options.min_peak_to_rest * rest) {
    activity.reason = "no crank-locked burst: the revolution-averaged envelope peaks at only " +
                      fixed(1.0 / rest, 2) + " x its rest power (a burst needs " +
                      formatNumber(options.min_peak_to_rest) + " x)";
    return activity;
  }
  const double detection = rest + options.detection_fraction * (1.0 - rest);
  activity.detection_level = std::sqrt(detection);
  const double cut_deg = quietArcCentreDeg(raw, detection * raw.peak_power);

  // stage 1, detection: runs above the low threshold; gaps shorter than merge_gap_s closed,
  // then runs shorter than min_burst_s dropped as artefacts
  std::vector<Run> runs;
  for (const Run& run : runsAbove(power, detection)) {
    if (!runs.empty() && time[run.first] - time[runs.back().last] < options.merge_gap_s) {
      runs.back().last = run.last;
    } else {
      runs.push_back(run);
    }
  }
  std::erase_if(runs,
                [&](const Run& r) { return time[r.last] - time[r.first] < options.min_burst_s; });

  // stage 2, per revolution wholly inside the recording (cut in the middle of the quiet
  // arc): the burst spans its first to its last run; its level is the mean power over the
  // span's middle half; each edge is first found as the first up- (last down-) crossing of
  // the half level, searched one RMS window beyond the span, then refined by areas
  const double rotation = channel.side == Side::left ? -180.0 : 0.0;
  std::vector<double> reach(angle);
  for (std::size_t i = 1; i < n; ++i) reach[i] = std::max(reach[i], reach[i - 1]);
  const std::size_t window = rmsWindowSamples(options.envelope, recording.sample_rate_hz);
  const auto area_half = static_cast<std::size_t>(
      std::lround(options.edge_area_halfwidth_windows * static_cast<double>(window)));
  const auto first_k = static_cast<long>(std::ceil((angle.front() - cut_deg) / 360.0));
  double edge_level_sum = 0.0;
  std::size_t next_run = 0;
  for (long k = first_k;; ++k) {
    const double start_deg = cut_deg + 360.0 * static_cast<double>(k);
    if (start_deg + 360.0 > angle.back()) break;
    const std::size_t begin = firstReaching(reach, start_deg);
    const std::size_t end = firstReaching(reach, start_deg + 360.0);  // exclusive
    while (next_run < runs.size() && runs[next_run].first < begin) ++next_run;
    std::size_t last_run = next_run;
    while (last_run < runs.size() && runs[last_run].first < end) ++last_run;
    if (last_run == next_run) continue;  // no burst in this revolution
    const std::size_t span_first = runs[next_run].first;
    const std::size_t span_last = std::min(runs[last_run - 1].last, end - 1);
    next_run = last_run;
    if (angle[span_last] - angle[span_first] >= 360.0 - 720.0 / options.profile_bins) {
      continue;  // active all round: no window
    }

    const std::size_t quarter = (span_last - span_first) / 4;
    double level = 0.0;
    for (std::size_t i = span_first + quarter; i <= span_last - quarter; ++i) level += power[i];
    level /= static_cast<double>(span_last - span_first - 2 * quarter + 1);
    const double edge = rest + options.edge_fraction * (level - rest);

    const std::size_t lo = std::max(begin, span_first >= window ? span_first - window : 0);
    const std::size_t hi = std::min(end - 1, span_last + window);
    std::size_t on = lo;
    while (on < hi && power[on] < edge) ++on;
    std::size_t off = hi;
    while (off > on && power[off] < edge) --off;
    // a crossing needs a sample below the edge level on the outside, inside the recording
    if (power[on] < edge || on == 0 || off + 1 >= n || power[on - 1] >= edge ||
        power[off + 1] >= edge) {
      continue;
    }
    const double on_deg = areaEdge(power, time, angle, on, area_half, rest, level, true);
    const double off_deg = areaEdge(power, time, angle, off, area_half, rest, level, false);
    activity.on_deg.push_back(wrapDegrees(on_deg + rotation));
    activity.off_deg.push_back(wrapDegrees(off_deg + rotation));
    edge_level_sum += std::sqrt(edge);
  }
  if (static_cast<int>(activity.on_deg.size()) < options.min_bursts) {
    activity.reason = "bursts found in only " + std::to_string(activity.on_deg.size()) +
                      " complete revolution(s); at least " + std::to_string(options.min_bursts) +
                      " are needed";
    return activity;
  }
  activity.edge_level = edge_level_sum / static_cast<double>(activity.on_deg.size());
  activity.on = circularSummary(activity.on_deg);
  activity.off = circularSummary(activity.off_deg);
  activity.used = true;
  return activity;
}

std::string checkOptions(const EmgPatternOptions& o) {
  const auto range = [](const char* name, double value, double lo, double hi) -> std::string {
    if (value >= lo && value <= hi) return {};
    return std::string(name) + " = " + formatNumber(value) + " is outside the allowed range [" +
           formatNumber(lo) + ", " + formatNumber(hi) + "]";
  };
  for (const std::string& message :
       {range("detection_fraction", o.detection_fraction, 0.01, 0.95),
        range("edge_fraction", o.edge_fraction, 0.05, 0.95),
        range("profile_bins", o.profile_bins, 12, 720),
        range("rest_quantile", o.rest_quantile, 0.0, 0.5),
        range("min_peak_to_rest", o.min_peak_to_rest, 1.0, 1e6),
        range("merge_gap_s", o.merge_gap_s, 0.0, 1.0),
        range("min_burst_s", o.min_burst_s, 0.0, 1.0), range("min_bursts", o.min_bursts, 1, 1e6),
        range("angle_step_deg", o.angle_step_deg, 1e-6, 10.0),
        range("rms_window_s", o.envelope.rms_window_s, 0.002, 1.0),
        range("filter_pad_s", o.envelope.filter_pad_s, 0.0, 10.0)}) {
    if (!message.empty()) return message;
  }
  if (o.name.empty()) return "the pattern name must not be empty";
  return {};
}

double rounded(double angle_deg, double step) {
  return wrapDegrees(std::round(angle_deg / step) * step);
}

std::string ordinal(int n) {
  const int last = n % 10;
  const char* suffix = (n / 10) % 10 == 1 ? "th"
                       : last == 1        ? "st"
                       : last == 2        ? "nd"
                       : last == 3        ? "rd"
                                          : "th";
  return std::to_string(n) + suffix;
}

std::string filterDescription(const EnvelopeOptions& e, double sample_rate_hz) {
  const std::string order = ordinal(e.filter_order);
  if (e.high_hz >= sample_rate_hz / 2.0) {
    return order + "-order Butterworth " + formatNumber(e.low_hz) + "-" + formatNumber(e.high_hz) +
           " Hz band-pass (upper edge at Nyquist: " + formatNumber(e.low_hz) +
           " Hz high-pass), zero phase";
  }
  return order + "-order Butterworth " + formatNumber(e.low_hz) + "-" + formatNumber(e.high_hz) +
         " Hz band-pass, zero phase";
}

}  // namespace

Result<EmgPatternResult> emgPattern(const EmgRecording& recording,
                                    const EmgPatternOptions& options) {
  const auto fail = [&recording](const std::string& message) {
    return Error{recording.source + ": " + message};
  };
  if (std::string message = checkOptions(options); !message.empty()) {
    return fail("EMG pattern options: " + message);
  }
  if (recording.time_s.size() < 2 ||
      recording.crank_unwrapped_deg.size() != recording.time_s.size()) {
    return fail("the recording has no checked crank angle (read it with parseEmgRecording)");
  }
  const auto filter = designEmgFilter(options.envelope, recording.sample_rate_hz);
  if (!filter) return fail(filter.error());

  EmgPatternResult result;
  result.revolutions = recording.completeRevolutions();
  result.mean_cadence_rpm = recording.meanCadenceRpm();
  for (const EmgChannel& channel : recording.channels) {
    result.channels.push_back(analyseChannel(recording, channel, filter.value(), options));
  }

  // one window per muscle group, pooling its right and (rotated) left channels
  std::string sources;
  for (int g = 0; g < kMuscleGroupCount; ++g) {
    GroupActivity group;
    group.muscle = static_cast<MuscleGroup>(g);
    std::vector<double> on, off;
    for (const ChannelActivity& c : result.channels) {
      if (!c.used || c.muscle != group.muscle) continue;
      group.channels.push_back(c.channel);
      on.insert(on.end(), c.on_deg.begin(), c.on_deg.end());
      off.insert(off.end(), c.off_deg.begin(), c.off_deg.end());
    }
    if (group.channels.empty()) continue;
    group.revolutions = static_cast<int>(on.size());
    group.on = circularSummary(on);
    group.off = circularSummary(off);
    StimulationWindow window;
    window.muscle = group.muscle;
    window.on_deg = rounded(group.on.mean_deg, options.angle_step_deg);
    window.off_deg = rounded(group.off.mean_deg, options.angle_step_deg);
    if (window.on_deg == window.off_deg) {
      return fail(std::string(toString(group.muscle)) + ": the mean ON and OFF angles coincide (" +
                  formatNumber(window.on_deg) + " deg); the bursts give no window");
    }
    result.pattern.muscles.push_back(window);
    result.groups.push_back(group);
    std::string pooled;
    for (const std::string& name : group.channels) pooled += (pooled.empty() ? "" : " + ") + name;
    sources += (sources.empty() ? "" : "; ") + std::string(toString(group.muscle)) + " from " +
               pooled + ", " + std::to_string(group.revolutions) + " revolutions";
  }
  if (result.pattern.muscles.empty()) {
    std::string reasons;
    for (const ChannelActivity& c : result.channels) {
      reasons += (reasons.empty() ? "" : "; ") + c.channel + ": " + c.reason;
    }
    return fail("no EMG channel shows a burst that repeats over the revolutions (" + reasons + ")");
  }

  result.pattern.name = options.name;
  const std::string file = std::filesystem::path(recording.source).filename().string();
  result.pattern.description =
      "EMG-based pattern from recording '" + file + "' (" + fixed(result.revolutions, 1) +
      " crank revolutions, mean " + fixed(result.mean_cadence_rpm, 1) + " RPM): " + sources + ". " +
      filterDescription(options.envelope, recording.sample_rate_hz) + ", " +
      formatNumber(std::round(
          static_cast<double>(rmsWindowSamples(options.envelope, recording.sample_rate_hz)) /
          recording.sample_rate_hz * 1e3)) +
      " ms RMS; per revolution ON/OFF at half its burst power (area-refined); circular means.";
  if (std::string message = validatePattern(result.pattern, recording.source); !message.empty()) {
    return Error{message};
  }
  return result;
}

}  // namespace fes::emg
