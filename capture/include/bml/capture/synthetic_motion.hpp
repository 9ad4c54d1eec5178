#pragma once
// Seeded smooth random joint trajectories (a drifting root plus a few harmonics per coordinate
// and optional sensor-like noise), for tests and the compression study without motion files.
#include <cstdint>

#include "bml/capture/trajectory.hpp"

namespace bml::capture {

struct SyntheticMotionOptions {
  int frames = 320;
  int joints = 24;
  double fps = 30.0;
  int harmonics = 4;           // per coordinate, 0.2-3 Hz
  double amplitude_m = 0.15;   // of the slowest harmonic
  double max_speed_mps = 1.5;  // root drift
  double noise_m = 0.003;      // Gaussian, per coordinate
};

// A T x 3K trajectory that is a pure function of (options, seed, index).
Trajectory synthetic_motion(const SyntheticMotionOptions& options, uint64_t seed, uint64_t index);

}  // namespace bml::capture
