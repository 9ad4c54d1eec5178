#pragma once
// manifest.json: the list of files an output directory holds, with SHA-256
// checksums and sizes, plus free-form metadata. Written last, atomically, so a
// directory with a manifest is complete.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace bml {

struct ManifestEntry {
  std::string path;  // relative to the manifest's directory, '/'-separated
  std::string sha256;
  uint64_t bytes = 0;
};

struct Manifest {
  int format_version = 1;
  std::string metadata_json = "{}";  // any JSON object (config, seed, tool versions, splits ...)
  std::vector<ManifestEntry> files;

  // Hashes `rel` under `dir` and records it (replacing an entry of the same path).
  void add_file(const std::filesystem::path& dir, const std::string& rel);
  void write(const std::filesystem::path& dir) const;
  // InputError (one line, with the JSON position) if missing or malformed.
  static Manifest read(const std::filesystem::path& dir);
};

struct VerifyResult {
  std::vector<std::string> missing, corrupt;
  size_t checked = 0;
  bool ok() const { return missing.empty() && corrupt.empty(); }
};

// Re-hashes every file listed in dir/manifest.json.
VerifyResult verify_manifest(const std::filesystem::path& dir);

}  // namespace bml
