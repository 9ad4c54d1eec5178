#include "pcd_header.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"

namespace bml::dataset {
namespace {

constexpr uint64_t kMaxPoints = 100'000'000;
constexpr size_t kMaxHeaderBytes = 1 << 16;

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

uint64_t number(const std::string& file, int line, const std::string& key, const std::string& text) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 12)
    throw InputError(file + ": line " + std::to_string(line) + ": " + key + ": '" + text +
                     "' is not a count");
  return std::stoull(text);
}

}  // namespace

void check_pcd_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  check_file_size(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open file");
  std::error_code ec;
  const uint64_t file_size = std::filesystem::file_size(path, ec);

  std::map<std::string, std::vector<std::string>> h;
  std::string line;
  int n = 0;
  size_t consumed = 0;
  while (std::getline(in, line)) {
    ++n;
    consumed += line.size() + 1;
    if (consumed > kMaxHeaderBytes) throw InputError(file + ": header longer than 64 KiB");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto w = words(line);
    static const char* keys[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                 "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    bool known = false;
    for (const char* k : keys) known |= w[0] == k;
    if (!known)
      throw InputError(file + ": line " + std::to_string(n) + ": unknown header key '" + w[0].substr(0, 32) +
                       "'");
    if (h.count(w[0])) throw InputError(file + ": line " + std::to_string(n) + ": duplicate " + w[0]);
    const std::string key = w[0];
    w.erase(w.begin());
    h[key] = w;
    if (key == "DATA") break;
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"})
    if (!h.count(k)) throw InputError(file + ": header has no " + k + " line");

  // Fields: one size, type and count each; sizes 1/2/4/8, types I/U/F (F only 4 or 8).
  const auto& fields = h["FIELDS"];
  const size_t nf = fields.size();
  if (nf == 0 || nf > 256) throw InputError(file + ": FIELDS: expected 1 to 256 names");
  std::vector<std::string> counts = h.count("COUNT") ? h["COUNT"] : std::vector<std::string>(nf, "1");
  if (h["SIZE"].size() != nf || h["TYPE"].size() != nf || counts.size() != nf)
    throw InputError(file + ": FIELDS, SIZE, TYPE and COUNT have different lengths");
  uint64_t point_step = 0;
  for (size_t i = 0; i < nf; ++i) {
    const uint64_t size = number(file, 0, "SIZE", h["SIZE"][i]);
    const std::string& type = h["TYPE"][i];
    const uint64_t count = number(file, 0, "COUNT", counts[i]);
    if (size != 1 && size != 2 && size != 4 && size != 8)
      throw InputError(file + ": SIZE of field '" + fields[i] + "' must be 1, 2, 4 or 8");
    if (type != "I" && type != "U" && type != "F")
      throw InputError(file + ": TYPE of field '" + fields[i] + "' must be I, U or F");
    if (type == "F" && size != 4 && size != 8)
      throw InputError(file + ": float field '" + fields[i] + "' must have SIZE 4 or 8");
    if (count == 0 || count > 4096)
      throw InputError(file + ": COUNT of field '" + fields[i] + "' out of range");
    point_step += size * count;
  }

  // Point counts must agree and stay within bounds.
  if (h["WIDTH"].size() != 1 || h["POINTS"].size() != 1)
    throw InputError(file + ": WIDTH and POINTS take one value");
  const uint64_t width = number(file, 0, "WIDTH", h["WIDTH"][0]);
  const uint64_t height =
      h.count("HEIGHT") && !h["HEIGHT"].empty() ? number(file, 0, "HEIGHT", h["HEIGHT"][0]) : 1;
  const uint64_t points = number(file, 0, "POINTS", h["POINTS"][0]);
  if (points > kMaxPoints || width > kMaxPoints || height > kMaxPoints)
    throw InputError(file + ": more than " + std::to_string(kMaxPoints) + " points");
  if (width * height != points)
    throw InputError(file + ": WIDTH x HEIGHT = " + std::to_string(width * height) +
                     " but POINTS = " + std::to_string(points));

  // The data section must hold what the header promises.
  if (h["DATA"].size() != 1) throw InputError(file + ": DATA takes one value");
  const std::string& data = h["DATA"][0];
  const uint64_t remaining = file_size >= consumed ? file_size - consumed : 0;
  if (data == "ascii") return;
  if (data == "binary") {
    if (remaining < points * point_step)
      throw InputError(file + ": truncated binary data (" + std::to_string(remaining) + " of " +
                       std::to_string(points * point_step) + " bytes)");
    return;
  }
  if (data != "binary_compressed")
    throw InputError(file + ": DATA must be ascii, binary or binary_compressed");
  if (points == 0) return;
  uint32_t sizes[2] = {0, 0};
  if (remaining < 8 || !in.read(reinterpret_cast<char*>(sizes), 8))
    throw InputError(file + ": truncated binary_compressed data");
  if (sizes[1] != points * point_step)
    throw InputError(file + ": binary_compressed uncompressed size " + std::to_string(sizes[1]) +
                     " does not match " + std::to_string(points * point_step));
  if (sizes[0] > remaining - 8)
    throw InputError(file + ": truncated binary_compressed data (" + std::to_string(remaining - 8) + " of " +
                     std::to_string(sizes[0]) + " bytes)");
}

}  // namespace bml::dataset
