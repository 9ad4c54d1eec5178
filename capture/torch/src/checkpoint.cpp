#include "bml/capture_torch/checkpoint.hpp"

#include <set>
#include <sstream>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"

namespace bml::capture_torch {

namespace {

constexpr int64_t kFormat = 1;

c10::Dict<std::string, torch::Tensor> to_dict(const torch::OrderedDict<std::string, torch::Tensor>& named) {
  c10::Dict<std::string, torch::Tensor> d;
  for (const auto& item : named) d.insert(item.key(), item.value().detach().to(torch::kCPU).clone());
  return d;
}

// Copies `stored` into the module's tensors of one kind ("parameter" or "buffer").
void restore(const std::string& file, const char* kind, const c10::IValue& stored,
             const torch::OrderedDict<std::string, torch::Tensor>& named, bool strict) {
  if (!stored.isGenericDict()) throw InputError(file + ": the " + kind + "s are not a dictionary");
  const auto dict = stored.toGenericDict();
  std::set<std::string> used;
  torch::NoGradGuard no_grad;
  for (const auto& item : named) {
    auto it = dict.find(item.key());
    if (it == dict.end()) {
      if (strict) throw InputError(file + ": missing " + kind + " '" + item.key() + "'");
      continue;
    }
    if (!it->value().isTensor()) throw InputError(file + ": " + kind + " '" + item.key() + "' is not a tensor");
    const auto value = it->value().toTensor();
    auto target = item.value();
    // Weights must be finite; buffers may hold -inf on purpose (attention masks), never NaN.
    const bool weights = std::string(kind) == "parameter";
    if (value.is_floating_point() &&
        (weights ? !torch::isfinite(value).all().item<bool>() : torch::isnan(value).any().item<bool>()))
      throw InputError(file + ": " + kind + " '" + item.key() + "' holds " +
                       (weights ? "NaN or infinite values" : "NaN values"));
    if (!value.sizes().equals(target.sizes())) {
      throw InputError(file + ": " + kind + " '" + item.key() + "' has shape " + c10::str(value.sizes()) +
                       ", the module has " + c10::str(target.sizes()));
    }
    target.copy_(value);
    used.insert(item.key());
  }
  if (strict && used.size() != dict.size()) {
    for (const auto& entry : dict) {
      const auto key = entry.key().toStringRef();
      if (!used.count(key)) throw InputError(file + ": unexpected " + kind + " '" + key + "'");
    }
  }
}

torch::serialize::InputArchive open(const std::filesystem::path& path, torch::Device device) {
  const std::string bytes = read_file(path);
  torch::serialize::InputArchive in;
  try {
    in.load_from(bytes.data(), bytes.size(), device);
  } catch (const c10::Error& e) {
    throw InputError(path.string() + ": not a checkpoint (" + e.what_without_backtrace() + ")");
  }
  return in;
}

CheckpointMeta read_meta(const std::string& file, torch::serialize::InputArchive& in) {
  c10::IValue format, json, step, epoch;
  if (!in.try_read("format", format) || !format.isInt() || format.toInt() != kFormat) {
    throw InputError(file + ": not a bmlicap checkpoint of format " + std::to_string(kFormat));
  }
  if (!in.try_read("meta_json", json) || !in.try_read("meta_step", step) || !in.try_read("meta_epoch", epoch) ||
      !json.isString() || !step.isInt() || !epoch.isInt())
    throw InputError(file + ": checkpoint metadata missing or of the wrong type");
  return {json.toStringRef(), step.toInt(), epoch.toInt()};
}

}  // namespace

void save_checkpoint(const std::filesystem::path& path, const torch::nn::Module& module,
                     const torch::optim::Optimizer* optimizer, const CheckpointMeta& meta) {
  torch::serialize::OutputArchive out;
  out.write("format", c10::IValue(kFormat));
  out.write("meta_json", c10::IValue(meta.json));
  out.write("meta_step", c10::IValue(meta.step));
  out.write("meta_epoch", c10::IValue(meta.epoch));
  out.write("parameters", c10::IValue(to_dict(module.named_parameters(true))));
  out.write("buffers", c10::IValue(to_dict(module.named_buffers(true))));
  if (optimizer) {
    torch::serialize::OutputArchive state;
    optimizer->save(state);
    out.write("optimizer", state);
  }
  std::ostringstream bytes;
  out.save_to(bytes);
  write_file_atomic(path, bytes.str());
}

CheckpointMeta load_checkpoint(const std::filesystem::path& path, torch::nn::Module& module,
                               torch::optim::Optimizer* optimizer, bool strict, torch::Device device) {
  const std::string file = path.string();
  auto in = open(path, device);
  try {
    CheckpointMeta meta = read_meta(file, in);
    c10::IValue params, buffers;
    if (!in.try_read("parameters", params) || !in.try_read("buffers", buffers))
      throw InputError(file + ": holds no parameters or buffers");
    restore(file, "parameter", params, module.named_parameters(true), strict);
    restore(file, "buffer", buffers, module.named_buffers(true), strict);
    if (optimizer) {
      torch::serialize::InputArchive state;
      if (!in.try_read("optimizer", state)) throw InputError(file + ": holds no optimizer state");
      optimizer->load(state);
    }
    return meta;
  } catch (const c10::Error& e) {
    throw InputError(file + ": malformed checkpoint (" + e.what_without_backtrace() + ")");
  }
}

CheckpointMeta read_checkpoint_meta(const std::filesystem::path& path) {
  auto in = open(path, torch::kCPU);
  return read_meta(path.string(), in);
}

}  // namespace bml::capture_torch
