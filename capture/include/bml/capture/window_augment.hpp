#pragma once
// Training-time augmentation of windows: the scene turned about the sensor's vertical axis.
// A spinning LiDAR samples every azimuth alike, so a subject turned about the sensor by a yaw
// is a scan the sensor could have made: the centred points, joints and offsets turn by Rz(yaw),
// the sensor-aligned root rotation by the same turn about the body's up axis, and the multi-level
// targets are rebuilt from the turned joints (not rotated: any level fit stays exact).
#include <cstdint>

#include "bml/capture/levels.hpp"
#include "bml/capture/window_dataset.hpp"

namespace bml::capture {

// `window` with its scene turned by `yaw` radians (counter-clockwise seen from above) about the
// sensor's Z axis; `levels` rebuilds the targets (the schedule the window was made with). The
// SMPL `trans` (dataset body frame, unused by training) is left as it was.
Window turned_about_sensor(const Window& window, double yaw, const LevelBuilder& levels);

// The yaw of window `window` in epoch `epoch`: uniform in [-pi, pi), a pure function of
// (seed, epoch, window).
double augment_yaw(uint64_t seed, uint64_t epoch, uint64_t window);
// Whether window `window` is mirrored in epoch `epoch` (probability 1/2), a pure function of
// (seed, epoch, window).
bool augment_mirror(uint64_t seed, uint64_t epoch, uint64_t window);

}  // namespace bml::capture
