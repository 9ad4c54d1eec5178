#include "bml/capture/synthetic_motion.hpp"

#include <cmath>

#include "bml/core/rng.hpp"

namespace bml::capture {

Trajectory synthetic_motion(const SyntheticMotionOptions& options, uint64_t seed, uint64_t index) {
  Stream shape(seed, index, "capture/synthetic_motion/shape");
  Stream noise(seed, index, "capture/synthetic_motion/noise");
  const int frames = options.frames;
  const int coords = 3 * options.joints;
  Trajectory out(frames, coords);

  // Root drift: one horizontal velocity shared by all joints.
  const double heading = shape.uniform(0.0, 2.0 * M_PI);
  const double speed = shape.uniform(0.0, options.max_speed_mps);
  const double vx = speed * std::cos(heading) / options.fps;
  const double vy = speed * std::sin(heading) / options.fps;

  for (int c = 0; c < coords; ++c) {
    // Rest position of the joint inside a body-sized box (Z up).
    const int axis = c % 3;
    const double rest = axis == 2 ? shape.uniform(0.0, 1.7) : shape.uniform(-0.3, 0.3);
    const double drift = axis == 0 ? vx : (axis == 1 ? vy : 0.0);
    out.col(c).setConstant(rest);
    for (int t = 0; t < frames; ++t) out(t, c) += drift * t;
    // Harmonics with amplitude falling as 1/f.
    for (int k = 0; k < options.harmonics; ++k) {
      const double f = shape.uniform(0.2, 3.0);
      const double a = options.amplitude_m * shape.uniform(0.3, 1.0) * 0.2 / f;
      const double phase = shape.uniform(0.0, 2.0 * M_PI);
      const double omega = 2.0 * M_PI * f / options.fps;
      for (int t = 0; t < frames; ++t) out(t, c) += a * std::sin(omega * t + phase);
    }
  }
  if (options.noise_m > 0.0) {
    for (int t = 0; t < frames; ++t) {
      for (int c = 0; c < coords; ++c) out(t, c) += noise.normal(0.0, options.noise_m);
    }
  }
  return out;
}

}  // namespace bml::capture
