#include "bml/capture/trajectory.hpp"

#include <stdexcept>
#include <string>

namespace bml::capture {

int joint_count(const Trajectory& trajectory) {
  if (trajectory.cols() % 3 != 0) {
    throw std::invalid_argument("trajectory: " + std::to_string(trajectory.cols()) +
                                " columns is not 3 per joint");
  }
  return static_cast<int>(trajectory.cols() / 3);
}

}  // namespace bml::capture
