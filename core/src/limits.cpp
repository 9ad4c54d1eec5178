#include "bml/core/limits.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fmt/format.h>

#include "bml/core/error.hpp"

namespace bml {
namespace {

std::atomic<uint64_t> g_max_file{ProcessLimits{}.max_file_bytes};
std::atomic<uint64_t> g_max_memory{0};

std::string mib(uint64_t bytes) {
  if (bytes < (1 << 20)) return fmt::format("{} bytes", bytes);
  return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / (1 << 20));
}

}  // namespace

void set_process_limits(const ProcessLimits& limits) {
  g_max_file = limits.max_file_bytes;
  g_max_memory = limits.max_memory_bytes;
}

ProcessLimits process_limits() {
  return {g_max_file, g_max_memory};
}

uint64_t resident_bytes() {
  // The second field of /proc/self/statm: resident pages.
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int n = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  return n == 2 ? resident * static_cast<uint64_t>(::sysconf(_SC_PAGESIZE)) : 0;
}

uint64_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(page) : 0;
}

void check_file_size(const std::filesystem::path& file, uint64_t max_bytes) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(file, ec);
  if (ec) return;  // the reader reports a missing or unreadable file itself
  const uint64_t cap = g_max_file;
  if (size > max_bytes && max_bytes <= cap)
    throw InputError(fmt::format("{}: file is {} bytes, over the limit of {} bytes for this kind of file",
                                 file.string(), size, max_bytes));
  if (size > cap)
    throw InputError(fmt::format("{}: file is {}, over the file size cap of {} (--max-file-mb)", file.string(),
                                 mib(size), mib(cap)));
}

void check_memory(const std::string& where) {
  const uint64_t cap = g_max_memory;
  if (cap == 0) return;
  const uint64_t rss = resident_bytes();
  if (rss > cap)
    throw ResourceError(fmt::format("{}: resident memory {} is over the cap of {} (--max-memory-mb); lower the "
                                    "workers, threads or batch, or raise the cap",
                                    where, mib(rss), mib(cap)));
}

}  // namespace bml
