# capture: the BMLiCap motion representation (Bézier chains, TAD, Resample, levels), the
# competing representations, the compression study and the input pipeline (windows of resampled,
# centred points with their targets, read from a generated dataset). Eigen only; LibTorch lives in torch/.
bml_add_module(capture
  SOURCES
    src/trajectory.cpp
    src/bezier_chain.cpp
    src/tad.cpp
    src/resample.cpp
    src/levels.cpp
    src/representation.cpp
    src/bezier_representations.cpp
    src/linear_keyframes.cpp
    src/dct.cpp
    src/bspline.cpp
    src/synthetic_motion.cpp
    src/compression_study.cpp
    src/point_sampling.cpp
    src/window_dataset.cpp
    src/window_cache.cpp
    src/window_augment.cpp
    src/train_config.cpp
  PUBLIC_DEPS
    bml::core
    Eigen3::Eigen
  PRIVATE_DEPS
    bml::bodies
    bml::dataset
    TBB::tbb
    nlohmann_json::nlohmann_json)

# The LibTorch facade: the differentiable Resample and the BMLiCap networks, loss and checkpoints.
bml_add_module(capture_torch
  DIR ${CMAKE_CURRENT_SOURCE_DIR}/torch
  SOURCES
    torch/src/resample_torch.cpp
    torch/src/point_ops.cpp
    torch/src/pointnet2.cpp
    torch/src/tmt.cpp
    torch/src/mma.cpp
    torch/src/stgcn.cpp
    torch/src/bmlicap_model.cpp
    torch/src/baselines.cpp
    torch/src/capture_net.cpp
    torch/src/loss.cpp
    torch/src/checkpoint.cpp
    torch/src/distributed.cpp
    torch/src/device.cpp
    torch/src/mirror.cpp
    torch/src/training_common.cpp
    torch/src/trainer.cpp
    torch/src/inference.cpp
    torch/src/pretrainer.cpp
  PUBLIC_DEPS
    bml::capture
    bml::bodies_torch
    bml_torch
  PRIVATE_DEPS
    bml::dataset
    nlohmann_json::nlohmann_json
    spdlog::spdlog
    fmt::fmt)
