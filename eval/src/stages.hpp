#pragma once
// The pipeline's stages, one file each (stage_<name>.cpp).
#include "bml/eval/pipeline.hpp"

namespace bml::eval {

void validate_generate(const RunConfig& config);
void run_generate(StageContext& context);

void validate_pretrain(const RunConfig& config);
void run_pretrain(StageContext& context);

void validate_train(const RunConfig& config);
void run_train(StageContext& context);

void validate_infer(const RunConfig& config);
void run_infer(StageContext& context);

void validate_evaluate(const RunConfig& config);
void run_evaluate(StageContext& context);

void validate_sweep(const RunConfig& config);
void run_sweep_stage(StageContext& context);

void validate_report(const RunConfig& config);
void run_report(StageContext& context);

void validate_representation_study(const RunConfig& config);
void run_representation_study(StageContext& context);

}  // namespace bml::eval
