# capture: the BMLiCap motion representation (Bézier chains, TAD, Resample, levels), the
# competing representations and the compression study. Eigen only; LibTorch lives in torch/.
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
  PUBLIC_DEPS
    bml::core
    Eigen3::Eigen)

# The differentiable, batched Resample for the aggregator (LibTorch facade).
bml_add_module(capture_torch
  DIR ${CMAKE_CURRENT_SOURCE_DIR}/torch
  SOURCES
    torch/src/resample_torch.cpp
  PUBLIC_DEPS
    bml::capture
    bml_torch)
