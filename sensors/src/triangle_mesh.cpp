#include "bml/sensors/triangle_mesh.hpp"

namespace bml::sensors {

std::string_view semantic_class_name(SemanticClass c) {
  switch (c) {
    case SemanticClass::None:
      return "none";
    case SemanticClass::Human:
      return "human";
    case SemanticClass::Ground:
      return "ground";
    case SemanticClass::StaticOccluder:
      return "static_occluder";
    case SemanticClass::DynamicOccluder:
      return "dynamic_occluder";
    case SemanticClass::Wall:
      return "wall";
    case SemanticClass::Pedestrian:
      return "pedestrian";
  }
  return "unknown";
}

void TriangleMesh::add_vertex(const Eigen::Vector3f& p) {
  vertices.insert(vertices.end(), {p.x(), p.y(), p.z()});
}

void TriangleMesh::add_triangle(uint32_t a, uint32_t b, uint32_t c) {
  triangles.insert(triangles.end(), {a, b, c});
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<uint32_t>(vertex_count());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (uint32_t i : other.triangles) triangles.push_back(i + base);
}

}  // namespace bml::sensors
