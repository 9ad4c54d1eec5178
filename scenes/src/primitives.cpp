#include "bml/scenes/primitives.hpp"

namespace bml::scenes {

sensors::TriangleMesh box_mesh(const Eigen::Vector3d& size) {
  sensors::TriangleMesh m;
  const float hx = static_cast<float>(size.x() / 2), hy = static_cast<float>(size.y() / 2),
              h = static_cast<float>(size.z());
  for (int i = 0; i < 8; ++i) m.add_vertex({(i & 1) ? hx : -hx, (i & 2) ? hy : -hy, (i & 4) ? h : 0.0f});
  // Two triangles per face, counter-clockwise seen from outside.
  const uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                             {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m.add_triangle(t[0], t[1], t[2]);
  return m;
}

sensors::TriangleMesh ground_mesh(double half_m, int cells) {
  sensors::TriangleMesh m;
  const double step = 2 * half_m / cells;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i)
      m.add_vertex({static_cast<float>(-half_m + i * step), static_cast<float>(-half_m + j * step), 0.0f});
  const auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (cells + 1) + i); };
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      m.add_triangle(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.add_triangle(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  return m;
}

sensors::TriangleMesh occluder_mesh(const Occluder& o) {
  return o.mesh ? *o.mesh : box_mesh(o.size);
}

}  // namespace bml::scenes
