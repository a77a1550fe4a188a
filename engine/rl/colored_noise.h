#pragma once
// Temporally correlated Gaussian exploration noise for the behaviour policy: sequences
// whose power spectral density falls as 1 / f^exponent (0: white, 1: pink, 2: red), with
// unit marginal variance, so they can replace SAC's per-step eps ~ N(0, 1) one for one
// (Eberhard et al., "Pink noise is all you need", ICLR 2023). Correlated noise shifts a
// whole stimulation window for a while instead of flickering it step by step.
#include <random>
#include <vector>

namespace fes::rl {

// `length` samples (length >= 1). Gaussian Fourier coefficients scaled by f^(-exponent/2)
// for f = 1/length ... 1/2 (the zero frequency takes the lowest's scale, as in Timmer and
// Koenig's method), transformed back and divided by the exact standard deviation of that
// transform, so every sample is N(0, 1).
// exponent in [0, 3]; same rng state, same sequence.
std::vector<double> coloredNoise(double exponent, int length, std::mt19937_64& rng);

}  // namespace fes::rl
