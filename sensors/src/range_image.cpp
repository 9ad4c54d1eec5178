#include "bml/sensors/range_image.hpp"

namespace bml::sensors {

RangeImage make_range_image(const PointFrame& frame, const SensorModel& model, bool destagger) {
  RangeImage img;
  img.rows = static_cast<int>(model.beams.size());
  img.cols = model.pattern.columns;
  const size_t n = static_cast<size_t>(img.rows) * img.cols;
  img.range.assign(n, 0.0f);
  img.intensity.assign(n, 0.0f);
  img.semantic.assign(n, 0);
  const std::vector<int> shift = destagger ? model.destagger_shift() : std::vector<int>(img.rows, 0);
  // First return of each (ring, column) wins; later returns of the same ray are skipped.
  for (size_t i = 0; i < frame.size(); ++i) {
    if (frame.return_index[i] != 0) continue;
    const int b = frame.beam[i];
    const int row = model.beams[b].ring;
    const int col = static_cast<int>((frame.column[i] + shift[b]) % static_cast<uint32_t>(img.cols));
    const size_t k = static_cast<size_t>(row) * img.cols + col;
    img.range[k] = frame.range[i];
    img.intensity[k] = frame.intensity[i];
    img.semantic[k] = frame.semantic[i];
  }
  return img;
}

}  // namespace bml::sensors
