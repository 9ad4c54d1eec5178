#include "bml/sensors/point_frame.hpp"

namespace bml::sensors {

void PointFrame::clear() {
  x.clear();
  y.clear();
  z.clear();
  intensity.clear();
  reflectivity.clear();
  ring.clear();
  beam.clear();
  column.clear();
  t.clear();
  return_index.clear();
  range.clear();
  clean_range.clear();
  cos_incidence.clear();
  semantic.clear();
  instance.clear();
  body_part.clear();
  nearest_vertex.clear();
  geometry.clear();
  primitive.clear();
  u.clear();
  v.clear();
}

void PointFrame::reserve(size_t n) {
  x.reserve(n);
  y.reserve(n);
  z.reserve(n);
  intensity.reserve(n);
  reflectivity.reserve(n);
  ring.reserve(n);
  beam.reserve(n);
  column.reserve(n);
  t.reserve(n);
  return_index.reserve(n);
  range.reserve(n);
  clean_range.reserve(n);
  cos_incidence.reserve(n);
  semantic.reserve(n);
  instance.reserve(n);
  body_part.reserve(n);
  nearest_vertex.reserve(n);
  geometry.reserve(n);
  primitive.reserve(n);
  u.reserve(n);
  v.reserve(n);
}

}  // namespace bml::sensors
