#include "bml/core/manifest.hpp"

#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/hash.hpp"

namespace bml {
namespace fs = std::filesystem;
using nlohmann::json;

void Manifest::add_file(const fs::path& dir, const std::string& rel) {
  const fs::path p = dir / rel;
  ManifestEntry e{rel, sha256_file(p), fs::file_size(p)};
  for (auto& f : files)
    if (f.path == rel) {
      f = e;
      return;
    }
  files.push_back(std::move(e));
}

void Manifest::write(const fs::path& dir) const {
  json j;
  j["format_version"] = format_version;
  j["metadata"] = json::parse(metadata_json);
  j["files"] = json::array();
  for (const auto& f : files)
    j["files"].push_back({{"path", f.path}, {"sha256", f.sha256}, {"bytes", f.bytes}});
  write_file_atomic(dir / "manifest.json", j.dump(1) + "\n");
}

Manifest Manifest::read(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  const std::string text = read_file(file, uint64_t{1} << 30);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file.string() + ": byte " + std::to_string(e.byte) + ": malformed JSON");
  } catch (const json::exception& e) {
    // A number beyond double range ("1e999") is out_of_range, not a parse error.
    throw InputError(file.string() + ": malformed JSON: " + e.what());
  }
  Manifest m;
  try {
    m.format_version = j.at("format_version").get<int>();
    if (j.contains("metadata")) m.metadata_json = j["metadata"].dump();
    for (const auto& f : j.at("files")) {
      ManifestEntry e{f.at("path").get<std::string>(), f.at("sha256").get<std::string>(),
                      f.at("bytes").get<uint64_t>()};
      if (e.path.empty() || fs::path(e.path).is_absolute() || e.path.find("..") != std::string::npos)
        throw InputError(file.string() + ": files: path '" + e.path + "' leaves the directory");
      m.files.push_back(std::move(e));
    }
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": " + e.what());
  }
  return m;
}

VerifyResult verify_manifest(const fs::path& dir) {
  const Manifest m = Manifest::read(dir);
  VerifyResult r;
  for (const auto& f : m.files) {
    const fs::path p = dir / f.path;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      r.missing.push_back(f.path);
      continue;
    }
    ++r.checked;
    if (fs::file_size(p, ec) != f.bytes || sha256_file(p) != f.sha256) r.corrupt.push_back(f.path);
  }
  return r;
}

}  // namespace bml
