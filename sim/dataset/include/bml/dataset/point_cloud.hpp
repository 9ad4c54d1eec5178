#pragma once
// The per-frame point cloud of a dataset, as stored in its PCD files: sensor
// frame coordinates (metres), intensity, ring, firing time since the frame
// start (s), semantic label, SMPL body part (-1 = none) and instance id.
#include <cstdint>
#include <string>
#include <vector>

namespace bml::dataset {

// Semantic labels written to the `label` field.
// Same values as the sensors module's SemanticClass.
enum class Label : uint8_t {
  kNone = 0,
  kHuman = 1,
  kGround = 2,
  kStaticOccluder = 3,
  kDynamicOccluder = 4,
  kWall = 5,
  kPedestrian = 6
};

struct PointCloud {
  std::vector<float> x, y, z, intensity, t;
  std::vector<uint16_t> ring;
  std::vector<uint8_t> label;
  std::vector<int16_t> part;
  std::vector<int32_t> instance;

  size_t size() const { return x.size(); }
  void resize(size_t n);
  // InputError naming `origin` unless every field has size() entries and coordinates are finite.
  void validate(const std::string& origin) const;
  // The points whose label equals `label`.
  PointCloud select(Label label) const;
  // The points at these indices, in their order.
  PointCloud subset(const std::vector<uint32_t>& indices) const;
};

}  // namespace bml::dataset
