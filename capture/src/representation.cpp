#include "bml/capture/representation.hpp"

#include <stdexcept>

#include "bezier_representations.hpp"
#include "bspline.hpp"
#include "dct.hpp"
#include "linear_keyframes.hpp"

namespace bml::capture {

std::unique_ptr<Representation> make_representation(std::string_view name) {
  if (name == "bezier_tad") return std::make_unique<BezierRepresentation>(true);
  if (name == "bezier_natural") return std::make_unique<BezierRepresentation>(false);
  if (name == "linear") return std::make_unique<LinearKeyframes>();
  if (name == "dct") return std::make_unique<DctTruncation>();
  if (name == "bspline") return std::make_unique<BsplineLeastSquares>();
  std::string known;
  for (const std::string& n : representation_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown representation '" + std::string(name) + "' (known: " + known + ")");
}

std::vector<std::string> representation_names() {
  return {"bezier_tad", "bezier_natural", "linear", "dct", "bspline"};
}

}  // namespace bml::capture
