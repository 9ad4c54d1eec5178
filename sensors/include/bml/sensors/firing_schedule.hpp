#pragma once
// The rays of one frame in firing order, as structure-of-arrays in the sensor frame.
//
// Ray i of a spinning sensor is beam i % beams of column i / beams, so the beams of one column
// are contiguous (coherent packets). Its time is column start + beam time offset, relative to
// the start of the frame.
#include <bml/sensors/sensor_model.hpp>
#include <cstdint>
#include <vector>

namespace bml::sensors {

struct RayBatch {
  std::vector<float> ox, oy, oz;  // origin
  std::vector<float> dx, dy, dz;  // unit direction
  std::vector<double> t;          // firing time in s since frame start
  std::vector<uint16_t> beam;
  std::vector<uint32_t> column;

  size_t size() const { return t.size(); }
  void resize(size_t n);
  void reserve(size_t n);
};

// Where each ray of a column-major grid (`columns` x `beams` rays, `subs` sub-rays per ray,
// index (c * beams + b) * subs + s) goes so that packets are coherent: tiles of up to 16
// columns x 16 beams, and inside a tile one beam's sub-ray across the columns is contiguous.
// A 16-ray packet is then one beam sweeping its neighbouring columns.
struct PacketLayout {
  std::vector<uint32_t> position;   // per grid index
  std::vector<size_t> tile_begin;   // tile t holds positions [tile_begin[t], tile_begin[t + 1])
  size_t tiles() const { return tile_begin.empty() ? 0 : tile_begin.size() - 1; }
};
void packet_layout(size_t columns, size_t beams, size_t subs, PacketLayout& out);

class FiringSchedule {
 public:
  explicit FiringSchedule(const SensorModel& model);

  const SensorModel& model() const { return model_; }
  int beams() const { return static_cast<int>(model_.beams.size()); }
  int columns() const { return model_.pattern.columns; }
  double frame_period_s() const { return model_.pattern.frame_period_s(); }
  // Firing time of column c (s since frame start).
  double column_time(int column) const;
  // All rays of frame `frame` (frame index only matters for non-repetitive patterns).
  const RayBatch& rays(uint64_t frame = 0) const;
  // Rays of columns [c0, c1) written into `out` (resized).
  void rays(uint64_t frame, int c0, int c1, RayBatch& out) const;

 private:
  void fill(uint64_t frame, int c0, int c1, RayBatch& out, size_t offset) const;
  SensorModel model_;
  mutable RayBatch cached_;
  mutable uint64_t cached_frame_ = ~uint64_t{0};
};

}  // namespace bml::sensors
