// The official SMPL model, read from its .npz layout, behind BodyModel.
#include <cmath>
#include <string>

#include "bml/bodies/body_model.hpp"
#include "bml/core/error.hpp"
#include "bml/core/npy.hpp"

namespace bml::bodies {
namespace {

// Array values as doubles after checking the shape (-1 = any extent).
std::vector<double> values(const npy::Archive& a, const std::string& name, const std::vector<long>& shape,
                           const std::string& origin) {
  const npy::Array& arr = npy::require(a, name, origin);
  arr.require_shape(shape);
  return arr.as_double(npy::Finite::kRequire);
}

SparseRows sparse_from_dense(const std::vector<double>& d, Eigen::Index rows, Eigen::Index cols) {
  std::vector<Eigen::Triplet<double>> trips;
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const double x = d[size_t(r * cols + c)];
      if (x != 0.0) trips.emplace_back(r, c, x);
    }
  SparseRows s(rows, cols);
  s.setFromTriplets(trips.begin(), trips.end());
  return s;
}

}  // namespace

std::shared_ptr<const BodyModel> load_smpl_npz(const std::filesystem::path& path) {
  const std::string origin = path.string();
  const npy::Archive a = npy::load_npz(path);

  // Mesh size from the template; every other array must agree with it.
  const npy::Array& vt = npy::require(a, "v_template", origin);
  vt.require_shape({-1, 3});
  const long nv = long(vt.shape[0]);
  if (nv < 4) throw InputError(origin + ": v_template: " + std::to_string(nv) + " vertices is no mesh");
  const npy::Array& sd = npy::require(a, "shapedirs", origin);
  sd.require_shape({nv, 3, -1});
  const long nb = long(sd.shape[2]);

  LbsModel m;
  const auto v = vt.as_double(npy::Finite::kRequire);
  m.v_template = Eigen::Map<const Vertices>(v.data(), nv, 3);
  const auto s = sd.as_double(npy::Finite::kRequire);
  m.shapedirs = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      s.data(), 3 * nv, nb);
  const auto p = values(a, "posedirs", {nv, 3, kNumPoseFeatures}, origin);
  m.posedirs = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      p.data(), 3 * nv, kNumPoseFeatures);
  m.joint_regressor = sparse_from_dense(values(a, "J_regressor", {kNumJoints, nv}, origin), kNumJoints, nv);

  // Skin weights: non-negative rows summing to one.
  const auto w = values(a, "weights", {nv, kNumJoints}, origin);
  for (long i = 0; i < nv; ++i) {
    double sum = 0;
    for (int k = 0; k < kNumJoints; ++k) {
      const double x = w[size_t(i * kNumJoints + k)];
      if (x < -1e-6)
        throw InputError(origin + ": weights: vertex " + std::to_string(i) + " has a negative weight");
      sum += x;
    }
    if (std::abs(sum - 1.0) > 1e-3)
      throw InputError(origin + ": weights: vertex " + std::to_string(i) + " sums to " + std::to_string(sum) +
                       ", not 1");
  }
  m.weights = sparse_from_dense(w, nv, kNumJoints);

  // The kinematic tree must be SMPL's.
  const npy::Array& kt = npy::require(a, "kintree_table", origin);
  kt.require_shape({2, kNumJoints});
  const auto tree = kt.as_int64();
  for (int k = 1; k < kNumJoints; ++k)
    if (tree[size_t(k)] != kParents[size_t(k)])
      throw InputError(origin + ": kintree_table: joint " + std::to_string(k) + " has parent " +
                       std::to_string(tree[size_t(k)]) + ", SMPL's is " +
                       std::to_string(kParents[size_t(k)]));

  // Faces index the vertices.
  const npy::Array& fa = npy::require(a, "f", origin);
  fa.require_shape({-1, 3});
  const auto f = fa.as_int64();
  m.faces.resize(Eigen::Index(fa.shape[0]), 3);
  for (size_t i = 0; i < f.size(); ++i) {
    if (f[i] < 0 || f[i] >= nv)
      throw InputError(origin + ": f: face " + std::to_string(i / 3) + " refers to vertex " +
                       std::to_string(f[i]) + " of " + std::to_string(nv));
    m.faces(Eigen::Index(i / 3), Eigen::Index(i % 3)) = int(f[i]);
  }

  // Parts: the joint with the largest weight, as SMPL's own segmentation does.
  m.parts.assign(size_t(nv), 0);
  for (long i = 0; i < nv; ++i) {
    int best = 0;
    for (int k = 1; k < kNumJoints; ++k)
      if (w[size_t(i * kNumJoints + k)] > w[size_t(i * kNumJoints + best)]) best = k;
    m.parts[size_t(i)] = best;
  }
  return std::make_shared<BodyModel>("smpl:" + origin, std::move(m));
}

}  // namespace bml::bodies
