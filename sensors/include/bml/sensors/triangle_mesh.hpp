#pragma once
// Triangle meshes handed to the ray caster and the labels the caster turns hits into.
#include <Eigen/Core>
#include <cstdint>
#include <string_view>
#include <vector>

namespace bml::sensors {

enum class SemanticClass : uint8_t {
  None = 0,
  Human = 1,
  Ground = 2,
  StaticOccluder = 3,
  DynamicOccluder = 4,
  Wall = 5,
  Pedestrian = 6,  // another person than the subject
};
std::string_view semantic_class_name(SemanticClass c);

struct TriangleMesh {
  // xyz per vertex, float for Embree.
  std::vector<float> vertices;
  std::vector<uint32_t> triangles;
  size_t vertex_count() const { return vertices.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
  void add_vertex(const Eigen::Vector3f& p);
  void add_triangle(uint32_t a, uint32_t b, uint32_t c);
  // Appends another mesh, offset by its vertex count.
  void append(const TriangleMesh& other);
};

// What a hit on a geometry means.
struct SurfaceLabels {
  SemanticClass semantic = SemanticClass::None;
  int32_t instance_id = -1;
  // Lambertian reflectivity in [0, 1].
  float reflectivity = 0.5f;
  // Optional per-vertex body part (size = vertex count) and per-vertex reflectivity.
  std::vector<int16_t> vertex_part;
  std::vector<float> vertex_reflectivity;
};

}  // namespace bml::sensors
