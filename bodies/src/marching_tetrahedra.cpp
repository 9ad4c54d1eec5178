#include "marching_tetrahedra.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace bml::bodies::detail {
namespace {

// Cube corners by bit (x = 1, y = 2, z = 4) and the six tetrahedra along 0-7.
constexpr std::array<std::array<int, 4>, 6> kTets = {
    {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}}};

struct Grid {
  Eigen::Vector3d origin;
  double h;
  int nx, ny, nz;
  int64_t index(int i, int j, int k) const { return (int64_t(k) * ny + j) * nx + i; }
  Eigen::Vector3d point(int64_t id) const {
    const int i = int(id % nx), j = int((id / nx) % ny), k = int(id / (int64_t(nx) * ny));
    return origin + h * Eigen::Vector3d(i, j, k);
  }
};

// Vertices live on grid edges; one vertex per crossed edge, shared by all tets.
class EdgeVertices {
 public:
  EdgeVertices(const Grid& grid, const std::vector<double>& values) : grid_(grid), values_(values) {}

  int at(int64_t a, int64_t b) {
    if (a > b) std::swap(a, b);
    const uint64_t key = (uint64_t(a) << 32) ^ uint64_t(b);
    const auto [it, inserted] = ids_.try_emplace(key, int(points_.size()));
    if (inserted) {
      const double fa = values_[size_t(a)], fb = values_[size_t(b)];
      const double t = fa / (fa - fb);
      points_.push_back(grid_.point(a) + t * (grid_.point(b) - grid_.point(a)));
    }
    return it->second;
  }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  const Grid& grid_;
  const std::vector<double>& values_;
  std::unordered_map<uint64_t, int> ids_;
  std::vector<Eigen::Vector3d> points_;
};

}  // namespace

TriangleMesh marching_tetrahedra(const std::function<double(const Eigen::Vector3d&)>& field,
                                 const Eigen::AlignedBox3d& box, double spacing) {
  Grid g;
  g.h = spacing;
  g.origin = box.min();
  const Eigen::Vector3d ext = box.max() - box.min();
  g.nx = int(std::ceil(ext.x() / spacing)) + 1;
  g.ny = int(std::ceil(ext.y() / spacing)) + 1;
  g.nz = int(std::ceil(ext.z() / spacing)) + 1;

  // Field samples; exact zeros are nudged so that no surface passes through a grid point.
  std::vector<double> values(size_t(g.nx) * g.ny * g.nz);
  tbb::parallel_for(0, g.nz, [&](int k) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const int64_t id = g.index(i, j, k);
        double f = field(g.point(id));
        if (f == 0.0) f = 1e-12;
        values[size_t(id)] = f;
      }
  });

  EdgeVertices verts(g, values);
  std::vector<Eigen::Vector3i> tris;
  const auto emit = [&](int a, int b, int c, const Eigen::Vector3d& outward) {
    const auto& p = verts.points();
    const Eigen::Vector3d n = (p[size_t(b)] - p[size_t(a)]).cross(p[size_t(c)] - p[size_t(a)]);
    if (n.dot(outward) >= 0)
      tris.emplace_back(a, b, c);
    else
      tris.emplace_back(a, c, b);
  };
  for (int k = 0; k + 1 < g.nz; ++k)
    for (int j = 0; j + 1 < g.ny; ++j)
      for (int i = 0; i + 1 < g.nx; ++i) {
        std::array<int64_t, 8> corner;
        for (int c = 0; c < 8; ++c) corner[c] = g.index(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
        for (const auto& tet : kTets) {
          std::array<int64_t, 4> in, out;
          int ni = 0, no = 0;
          for (int c : tet) {
            const int64_t id = corner[size_t(c)];
            if (values[size_t(id)] < 0)
              in[size_t(ni++)] = id;
            else
              out[size_t(no++)] = id;
          }
          if (ni == 0 || no == 0) continue;
          // Outward = from the mean inside corner to the mean outside corner.
          Eigen::Vector3d cin = Eigen::Vector3d::Zero(), cout = Eigen::Vector3d::Zero();
          for (int q = 0; q < ni; ++q) cin += g.point(in[size_t(q)]) / ni;
          for (int q = 0; q < no; ++q) cout += g.point(out[size_t(q)]) / no;
          const Eigen::Vector3d dir = cout - cin;
          if (ni == 1) {
            emit(verts.at(in[0], out[0]), verts.at(in[0], out[1]), verts.at(in[0], out[2]), dir);
          } else if (ni == 3) {
            emit(verts.at(out[0], in[0]), verts.at(out[0], in[1]), verts.at(out[0], in[2]), dir);
          } else {
            // Two in, two out: the four crossed edges form the quad a-c, a-d, b-d, b-c.
            const int ac = verts.at(in[0], out[0]), ad = verts.at(in[0], out[1]);
            const int bd = verts.at(in[1], out[1]), bc = verts.at(in[1], out[0]);
            emit(ac, ad, bd, dir);
            emit(ac, bd, bc, dir);
          }
        }
      }

  TriangleMesh mesh;
  const auto& p = verts.points();
  mesh.vertices.resize(Eigen::Index(p.size()), 3);
  for (size_t v = 0; v < p.size(); ++v) mesh.vertices.row(Eigen::Index(v)) = p[v].transpose();
  mesh.faces.resize(Eigen::Index(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f) mesh.faces.row(Eigen::Index(f)) = tris[f].transpose();
  return mesh;
}

void keep_largest_component(TriangleMesh& mesh) {
  const int nv = int(mesh.vertices.rows());
  // Union-find over vertices joined by faces.
  std::vector<int> parent(static_cast<size_t>(nv));
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  };
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int e = 1; e < 3; ++e) parent[size_t(find(mesh.faces(f, e)))] = find(mesh.faces(f, 0));
  std::vector<int> count(static_cast<size_t>(nv), 0);
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) ++count[size_t(find(mesh.faces(f, 0)))];
  const int best = int(std::max_element(count.begin(), count.end()) - count.begin());

  // Renumber the kept vertices in their original order.
  std::vector<int> remap(static_cast<size_t>(nv), -1);
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    if (find(mesh.faces(f, 0)) == best) faces.emplace_back(mesh.faces.row(f).transpose());
  for (const auto& f : faces)
    for (int e = 0; e < 3; ++e) remap[size_t(f[e])] = 0;
  int next = 0;
  for (auto& r : remap)
    if (r == 0) r = next++;
  Vertices v(next, 3);
  for (int i = 0; i < nv; ++i)
    if (remap[size_t(i)] >= 0) v.row(remap[size_t(i)]) = mesh.vertices.row(i);
  Faces out(Eigen::Index(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int e = 0; e < 3; ++e) out(Eigen::Index(f), e) = remap[size_t(faces[f][e])];
  mesh.vertices = std::move(v);
  mesh.faces = std::move(out);
}

}  // namespace bml::bodies::detail
