#include "bml/dataset/point_cloud.hpp"

#include <cmath>

#include "bml/core/error.hpp"

namespace bml::dataset {

void PointCloud::resize(size_t n) {
  x.resize(n);
  y.resize(n);
  z.resize(n);
  intensity.resize(n);
  t.resize(n);
  ring.resize(n);
  label.resize(n);
  part.resize(n, -1);
  instance.resize(n);
}

void PointCloud::validate(const std::string& origin) const {
  const size_t n = x.size();
  if (y.size() != n || z.size() != n || intensity.size() != n || t.size() != n || ring.size() != n ||
      label.size() != n || part.size() != n || instance.size() != n)
    throw InputError(origin + ": point fields have different lengths");
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i]) || !std::isfinite(z[i]) ||
        !std::isfinite(intensity[i]) || !std::isfinite(t[i]))
      throw InputError(origin + ": point " + std::to_string(i) + ": non-finite value");
}

PointCloud PointCloud::select(Label wanted) const {
  std::vector<uint32_t> keep;
  for (size_t i = 0; i < size(); ++i)
    if (label[i] == static_cast<uint8_t>(wanted)) keep.push_back(static_cast<uint32_t>(i));
  return subset(keep);
}

PointCloud PointCloud::subset(const std::vector<uint32_t>& indices) const {
  PointCloud out;
  out.resize(indices.size());
  for (size_t k = 0; k < indices.size(); ++k) {
    const size_t i = indices[k];
    out.x[k] = x.at(i);
    out.y[k] = y[i];
    out.z[k] = z[i];
    out.intensity[k] = intensity[i];
    out.t[k] = t[i];
    out.ring[k] = ring[i];
    out.label[k] = label[i];
    out.part[k] = part[i];
    out.instance[k] = instance[i];
  }
  return out;
}

}  // namespace bml::dataset
