#include "capture_net.hpp"

#include "bml/capture_torch/baselines.hpp"
#include "training_common.hpp"

namespace bml::capture_torch {

CaptureNet::CaptureNet(const capture::TrainConfig& c) {
  if (c.architecture == "bmlicap") {
    BmlicapModel m(model_config(c));
    module_ = m.ptr();
    encoder_ = m->encoder();
    encode_ = [m](const torch::Tensor& points) mutable { return m->encode(points); };
    features_ = [m](const torch::Tensor& features) mutable { return m->forward_features(features); };
    return;
  }
  RecurrentCaptureConfig r = c.architecture == "lidarcap" ? RecurrentCaptureConfig::lidarcap(c.model)
                                                          : RecurrentCaptureConfig::livehps(c.model);
  r.frames = c.window;
  r.num_points = c.points;
  r.rot6d = c.rot6d == "row" ? Rot6dConvention::kRow : Rot6dConvention::kColumn;
  clamp_centroids(r.pointnet2, c.points);
  RecurrentCapture m(r);
  module_ = m.ptr();
  encoder_ = m->encoder();
  encode_ = [m](const torch::Tensor& points) mutable { return m->encode(points); };
  features_ = [m](const torch::Tensor& features) mutable { return m->forward_features(features); };
  levels_ = false;
}

}  // namespace bml::capture_torch
