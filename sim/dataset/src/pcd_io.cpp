#include "bml/dataset/pcd_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/hash.hpp"
#include "lzf.hpp"
#include "pcd_header.hpp"

namespace bml::dataset {
namespace fs = std::filesystem;
namespace {

struct FieldSpec {
  const char* name;
  uint8_t type;
  uint32_t size;
};

// Declared order = byte order in each point (readers assume cumulative offsets).
const FieldSpec kFields[] = {
    {"x", pcl::PCLPointField::FLOAT32, 4},      {"y", pcl::PCLPointField::FLOAT32, 4},
    {"z", pcl::PCLPointField::FLOAT32, 4},      {"intensity", pcl::PCLPointField::FLOAT32, 4},
    {"ring", pcl::PCLPointField::UINT16, 2},    {"t", pcl::PCLPointField::FLOAT32, 4},
    {"label", pcl::PCLPointField::UINT8, 1},    {"part", pcl::PCLPointField::INT16, 2},
    {"instance", pcl::PCLPointField::INT32, 4},
};

// One element of a field as double, whatever its stored type.
double get(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, size_t point) {
  const uint8_t* p = c.data.data() + point * c.point_step + f.offset;
  switch (f.datatype) {
    case pcl::PCLPointField::INT8: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return 0.0;
  }
}

size_t type_size(uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// The PCD v0.7 header of n points of kFields, ending with the DATA line.
std::string pcd_header(size_t n, const char* data) {
  std::string fields = "FIELDS", sizes = "SIZE", types = "TYPE", counts = "COUNT";
  for (const auto& f : kFields) {
    fields += std::string(" ") + f.name;
    sizes += " " + std::to_string(f.size);
    const bool is_signed = f.type == pcl::PCLPointField::INT16 || f.type == pcl::PCLPointField::INT32;
    types += f.type == pcl::PCLPointField::FLOAT32 ? " F" : is_signed ? " I" : " U";
    counts += " 1";
  }
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n" + fields + "\n" + sizes + "\n" + types +
         "\n" + counts + "\nWIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(n) + "\nDATA " + data + "\n";
}

// binary_compressed as PCL writes it: the header, the compressed and raw sizes (uint32), then LZF
// of the fields one after another (all x, then all y, ...). `raw` and `out` are buffers the caller
// keeps, so a frame allocates nothing once they have grown.
void encode_binary_compressed(const PointCloud& cloud, std::vector<uint8_t>& raw, std::string& out) {
  const size_t n = cloud.size();
  size_t point_step = 0;
  for (const auto& f : kFields) point_step += f.size;
  const size_t raw_size = n * point_step;
  if (raw_size > UINT32_MAX / 2) throw RuntimeError("PCD: " + std::to_string(n) + " points are too many for one file");
  raw.resize(raw_size);
  size_t at = 0;
  const auto block = [&](const auto& v) {
    const size_t bytes = v.size() * sizeof(v[0]);
    if (bytes) std::memcpy(raw.data() + at, v.data(), bytes);
    at += bytes;
  };
  block(cloud.x);
  block(cloud.y);
  block(cloud.z);
  block(cloud.intensity);
  block(cloud.ring);
  block(cloud.t);
  block(cloud.label);
  block(cloud.part);
  block(cloud.instance);

  // LZF grows incompressible input by at most 1/32 plus a byte.
  // assign() keeps the buffer's capacity, a move-assignment would not.
  out.assign(pcd_header(n, "binary_compressed").c_str());
  const size_t head = out.size();
  const size_t capacity = raw_size + raw_size / 16 + 64;
  out.resize(head + 8 + capacity);
  const size_t packed =
      lzf_compress(raw.data(), raw_size, reinterpret_cast<uint8_t*>(out.data() + head + 8), capacity);
  if (packed == 0) throw RuntimeError("PCD: LZF compression failed");
  const uint32_t sizes[2] = {static_cast<uint32_t>(packed), static_cast<uint32_t>(raw_size)};
  std::memcpy(out.data() + head, sizes, sizeof sizes);
  out.resize(head + 8 + packed);
}

}  // namespace

FileRecord write_pcd(const fs::path& path, const PointCloud& cloud) {
  cloud.validate(path.string());
  // binary_compressed cannot hold zero points; an empty frame is written as ASCII.
  thread_local std::vector<uint8_t> raw;
  thread_local std::string bytes;
  if (cloud.size() > 0) {
    encode_binary_compressed(cloud, raw, bytes);
  } else {
    bytes.assign(pcd_header(0, "ascii").c_str());
  }
  // Not fsynced one by one: a sequence counts as done only once its checksums are in place.
  write_file_atomic(path, bytes, FileSync::kNone);
  return {static_cast<uint64_t>(bytes.size()), sha256_hex(bytes)};
}

PointCloud read_pcd(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": file not found");
  check_pcd_file(path);
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pcl::PCLPointCloud2 c;
  pcl::PCDReader reader;
  if (reader.read(path.string(), c) < 0) throw InputError(path.string() + ": malformed PCD file");
  const size_t n = static_cast<size_t>(c.width) * c.height;
  if (c.data.size() < n * c.point_step) throw InputError(path.string() + ": truncated PCD data");

  auto field = [&](const char* name) -> const pcl::PCLPointField* {
    for (const auto& f : c.fields)
      if (f.name == name) {
        if (type_size(f.datatype) == 0 || f.offset + type_size(f.datatype) > c.point_step)
          throw InputError(path.string() + ": field '" + name + "' has an invalid type or offset");
        return &f;
      }
    return nullptr;
  };
  const pcl::PCLPointField *fx = field("x"), *fy = field("y"), *fz = field("z");
  if (!fx || !fy || !fz) throw InputError(path.string() + ": PCD has no x y z fields");
  const pcl::PCLPointField *fi = field("intensity"), *fr = field("ring"), *ft = field("t"),
                           *fl = field("label"), *fp = field("part"), *fn = field("instance");

  // An integer field's value, refused unless integral and within [lo, hi].
  const auto integer = [&](const pcl::PCLPointField& f, size_t i, double lo, double hi) {
    const double v = get(c, f, i);
    if (!(v >= lo && v <= hi && v == std::floor(v)))
      throw InputError(path.string() + ": point " + std::to_string(i) + ": " + f.name + " " + std::to_string(v) +
                       " is not an integer in [" + std::to_string(static_cast<long>(lo)) + ", " +
                       std::to_string(static_cast<long>(hi)) + "]");
    return v;
  };
  PointCloud out;
  out.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out.x[i] = static_cast<float>(get(c, *fx, i));
    out.y[i] = static_cast<float>(get(c, *fy, i));
    out.z[i] = static_cast<float>(get(c, *fz, i));
    out.intensity[i] = fi ? static_cast<float>(get(c, *fi, i)) : 0.0f;
    out.ring[i] = fr ? static_cast<uint16_t>(integer(*fr, i, 0, 65535)) : 0;
    out.t[i] = ft ? static_cast<float>(get(c, *ft, i)) : 0.0f;
    out.label[i] = fl ? static_cast<uint8_t>(integer(*fl, i, 0, 255)) : 0;
    out.part[i] = fp ? static_cast<int16_t>(integer(*fp, i, -32768, 32767)) : int16_t{-1};
    out.instance[i] = fn ? static_cast<int32_t>(integer(*fn, i, -2147483648.0, 2147483647.0)) : 0;
  }
  out.validate(path.string());
  return out;
}

}  // namespace bml::dataset
