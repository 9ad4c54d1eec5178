#include "bml/core/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"

namespace bml {
namespace fs = std::filesystem;
namespace {

fs::path temp_name(const fs::path& path) {
  return path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
}

[[noreturn]] void os_fail(const fs::path& path, const char* what, int err) {
  throw RuntimeError(path.string() + ": " + what + ": " + std::strerror(err));
}

void fsync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view bytes, FileSync sync) {
  const fs::path tmp = temp_name(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) os_fail(path, "cannot create file", errno);
  size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      os_fail(path, "write failed", err);
    }
    off += static_cast<size_t>(n);
  }
  if ((sync == FileSync::kFsync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    os_fail(path, "cannot flush file", err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    os_fail(path, "cannot rename temp file into place", err);
  }
  if (sync == FileSync::kFsync) fsync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path());
}

std::string read_file(const fs::path& path, uint64_t max_bytes) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": file not found");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string() + ": cannot read size: " + ec.message());
  check_file_size(path, max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file");
  std::string data(size, '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<uint64_t>(in.gcount()) != size) throw InputError(path.string() + ": short read");
  return data;
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)), temp_(temp_name(path_)) {
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) os_fail(path_, "cannot create file", errno);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  fs::remove(temp_, ec);
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) os_fail(path_, "write failed", errno ? errno : EIO);
  out_.close();
  fsync_path(temp_);
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int err = errno;
    std::error_code ec;
    fs::remove(temp_, ec);
    os_fail(path_, "cannot rename temp file into place", err);
  }
  committed_ = true;
}

OutputDir::OutputDir(fs::path dir, ExistingOutput mode) : dir_(std::move(dir)) {
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec))
      throw InputError(dir_.string() + ": output path exists and is not a directory");
    const bool empty = fs::is_empty(dir_, ec);
    if (!empty && mode == ExistingOutput::kRefuse)
      throw InputError(dir_.string() + ": output directory is not empty (use --resume or --force)");
    return;
  }
  fs::create_directories(dir_, ec);
  if (ec) throw RuntimeError(dir_.string() + ": cannot create output directory: " + ec.message());
  created_ = true;
}

OutputDir::~OutputDir() {
  if (created_ && !keep_) {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
}

}  // namespace bml
