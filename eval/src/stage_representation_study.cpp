#include <spdlog/spdlog.h>

#include <algorithm>
#include <bml/capture/compression_study.hpp>
#include <bml/capture/representation.hpp>

#include "bml/core/error.hpp"
#include "bml/eval/motion_input.hpp"
#include "stages.hpp"

namespace bml::eval {

void validate_representation_study(const RunConfig& config) {
  if (config.motion.source == "bvh" && config.motion.file.empty())
    throw InputError("motion.file: needed for motion.source '" + config.motion.source + "'");
  const auto known = capture::representation_names();
  for (const auto& name : config.representation_study.representations)
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError("representation_study.representations: unknown representation '" + name + "'");
}

void run_representation_study(StageContext& context) {
  const auto clips = load_joint_clips(context.config.motion, context.config.run.seed);
  capture::StudyOptions options;
  options.window = context.config.representation_study.window;
  options.fractions = context.config.representation_study.fractions;
  options.representations = context.config.representation_study.representations;
  const auto rows = capture::run_compression_study(clips, options);
  capture::write_study(rows, context.out / "representation_study");
  for (const char* ext : {".csv", ".md", ".png"})
    context.manifest.add_file(context.out, std::string("representation_study") + ext);
  spdlog::info("representation study: {} rows over {} clips", rows.size(), clips.size());
}

}  // namespace bml::eval
