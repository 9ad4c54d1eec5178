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
  PointCloud out;
  for (size_t i = 0; i < size(); ++i) {
    if (label[i] != static_cast<uint8_t>(wanted)) continue;
    out.x.push_back(x[i]);
    out.y.push_back(y[i]);
    out.z.push_back(z[i]);
    out.intensity.push_back(intensity[i]);
    out.t.push_back(t[i]);
    out.ring.push_back(ring[i]);
    out.label.push_back(label[i]);
    out.part.push_back(part[i]);
    out.instance.push_back(instance[i]);
  }
  return out;
}

}  // namespace bml::dataset
