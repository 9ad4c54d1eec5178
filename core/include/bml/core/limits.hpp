#pragma once
// Process-wide resource caps, set once by the CLI (--max-file-mb, --max-memory-mb): every reader
// refuses a larger input file, and long loops (generation frames, training batches, inference
// windows, sweep cells) check the resident memory, so a run stops with a clear error instead of
// being killed by the OOM killer.
#include <cstdint>
#include <filesystem>
#include <string>

namespace bml {

struct ProcessLimits {
  uint64_t max_file_bytes = uint64_t{4} << 30;
  uint64_t max_memory_bytes = 0;  // 0: no cap
};

void set_process_limits(const ProcessLimits& limits);
ProcessLimits process_limits();

// Resident set size of this process, and the machine's physical memory (0 if unknown).
uint64_t resident_bytes();
uint64_t physical_memory_bytes();

// InputError naming the file when it is larger than the file cap (or `max_bytes`, if lower).
void check_file_size(const std::filesystem::path& file, uint64_t max_bytes = UINT64_MAX);

// ResourceError naming `where` when the resident size is above the memory cap.
void check_memory(const std::string& where);

}  // namespace bml
