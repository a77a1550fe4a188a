#pragma once
// Synthetic surface EMG of voluntary cycling with known ON intervals: band-limited noise
// bursts gated by crank angle, on a varying cadence, with revolution-to-revolution jitter
// of the edges and the amplitude, an amplifier noise floor, 50 Hz mains hum, electrode
// offset and baseline drift. Seeded and deterministic; used by the tests and to make
// resources/emg/example_recording.csv (exampleRecordingSpec()).
#include <cstdint>
#include <vector>

#include "emg/emg_recording.h"

namespace fes::emg {

struct SyntheticChannel {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  Side side = Side::right;
  // the true window in the right-leg convention of fescycle.pattern/1: a right channel
  // bursts at right-crank angles [on, off), a left one at [on + 180, off + 180)
  double on_deg = 0.0, off_deg = 90.0;
  double amplitude_mV = 0.5;  // RMS of the burst
};

struct SyntheticEmgSpec {
  std::vector<SyntheticChannel> channels;
  double seconds = 20.0;
  double sample_rate_hz = kEmgSampleRateHz;
  double start_deg = 0.0;  // right crank angle at t = 0
  double mean_cadence_rpm = 60.0;
  double cadence_swing_rpm = 10.0;  // cadence = mean + swing sin(2 pi t / period)
  double cadence_period_s = 8.0;
  double edge_jitter_deg = 3.0;   // SD of each revolution's ON and OFF angle
  double amplitude_spread = 0.2;  // SD of each revolution's burst amplitude, relative
  double carrier_low_hz = 20.0;   // band of the muscle's noise carrier (4th order)
  double carrier_high_hz = 150.0;
  double noise_floor_mV = 0.02;  // RMS of the broadband amplifier noise
  double hum_mV = 0.05;          // amplitude of the 50 Hz mains hum
  double offset_mV = 0.3;        // electrode DC offset
  double drift_mV = 0.2;         // amplitude of a 0.3 Hz baseline wander
  std::uint64_t seed = 1;
};

// The recording (source "synthetic"); crank_angle_deg and crank_unwrapped_deg are exact.
EmgRecording synthesizeEmgRecording(const SyntheticEmgSpec& spec);

// The spec of the shipped example: 20 s, seed 2023, quadriceps (wrapping past 0 deg),
// hamstrings and gluteus maximus on the right, hamstrings on the left.
SyntheticEmgSpec exampleRecordingSpec();

}  // namespace fes::emg
