#pragma once
// File output that is never half-written, and guarded output directories.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace bml {

// Whether an atomic write waits for the data to reach the disk.
enum class FileSync { kFsync, kNone };

// Size and SHA-256 (hex) of a file's bytes.
struct FileRecord {
  uint64_t bytes = 0;
  std::string sha256;
};

// Writes `bytes` to a temp file beside `path`, fsyncs it (unless kNone) and renames it over
// `path`. Throws RuntimeError naming the file and the OS error (disk full,
// permission denied ...); the temp file is removed on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view bytes,
                       FileSync sync = FileSync::kFsync);

// Reads a whole file; InputError if it is missing, unreadable, or larger than max_bytes or the
// process's file size cap (limits.hpp).
std::string read_file(const std::filesystem::path& path, uint64_t max_bytes = UINT64_MAX);

// A stream to a temp file that becomes `path` only on commit().
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path path_, temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// How an existing output directory is treated.
enum class ExistingOutput { kRefuse, kResume, kOverwrite };

// An output directory that is removed again unless keep() is called, if this
// object created it. A non-empty existing directory is refused (InputError)
// unless resume or overwrite is asked for.
class OutputDir {
 public:
  OutputDir(std::filesystem::path dir, ExistingOutput mode);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  const std::filesystem::path& path() const { return dir_; }
  void keep() { keep_ = true; }

 private:
  std::filesystem::path dir_;
  bool created_ = false;
  bool keep_ = false;
};

}  // namespace bml
