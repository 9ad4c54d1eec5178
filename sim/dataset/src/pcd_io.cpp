#include "bml/dataset/pcd_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <unistd.h>

#include <cmath>
#include <cstring>

#include "bml/core/error.hpp"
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

template <class T>
void put(std::vector<uint8_t>& data, size_t at, T v) {
  std::memcpy(data.data() + at, &v, sizeof v);
}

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

}  // namespace

void write_pcd(const fs::path& path, const PointCloud& cloud) {
  cloud.validate(path.string());
  pcl::PCLPointCloud2 c;
  uint32_t offset = 0;
  for (const auto& f : kFields) {
    pcl::PCLPointField field;
    field.name = f.name;
    field.offset = offset;
    field.datatype = f.type;
    field.count = 1;
    c.fields.push_back(field);
    offset += f.size;
  }
  const size_t n = cloud.size();
  c.point_step = offset;
  c.width = static_cast<uint32_t>(n);
  c.height = 1;
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.data.resize(static_cast<size_t>(c.row_step));
  for (size_t i = 0; i < n; ++i) {
    const size_t b = i * c.point_step;
    put(c.data, b + 0, cloud.x[i]);
    put(c.data, b + 4, cloud.y[i]);
    put(c.data, b + 8, cloud.z[i]);
    put(c.data, b + 12, cloud.intensity[i]);
    put(c.data, b + 16, cloud.ring[i]);
    put(c.data, b + 18, cloud.t[i]);
    put(c.data, b + 22, cloud.label[i]);
    put(c.data, b + 23, cloud.part[i]);
    put(c.data, b + 25, cloud.instance[i]);
  }

  // PCL writes to a temp name beside the target; the rename makes it appear whole.
  const fs::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  pcl::PCDWriter writer;
  // binary_compressed cannot hold zero points; an empty frame is written as ASCII.
  const int rc = n > 0 ? writer.writeBinaryCompressed(tmp.string(), c) : writer.writeASCII(tmp.string(), c);
  std::error_code ec;
  if (rc != 0) {
    fs::remove(tmp, ec);
    // PCL's writer keeps no errno (it is overwritten by then): name the usual causes.
    throw RuntimeError(path.string() + ": cannot write PCD file (disk full, file size limit or no permission)");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RuntimeError(path.string() + ": cannot rename temp file into place: " + ec.message());
  }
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
