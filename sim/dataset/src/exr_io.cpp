#include "bml/dataset/exr_io.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <unistd.h>

#include <cmath>

#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"

namespace bml::dataset {
namespace fs = std::filesystem;

void write_range_exr(const fs::path& path, const RangeImageRecord& im) {
  const size_t n = static_cast<size_t>(im.rows) * static_cast<size_t>(im.cols);
  if (im.rows <= 0 || im.cols <= 0 || im.range.size() != n || im.intensity.size() != n ||
      im.label.size() != n)
    throw RuntimeError(path.string() + ": range image channels do not match " + std::to_string(im.rows) +
                       "x" + std::to_string(im.cols));
  const fs::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
  try {
    Imf::Header header(im.cols, im.rows);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(float), ys = sizeof(float) * static_cast<size_t>(im.cols);
    for (const auto& [name, data] : {std::pair<const char*, const std::vector<float>*>{"range", &im.range},
                                     {"intensity", &im.intensity},
                                     {"label", &im.label}}) {
      header.channels().insert(name, Imf::Channel(Imf::FLOAT));
      fb.insert(name,
                Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(data->data())), xs, ys));
    }
    Imf::OutputFile file(tmp.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(im.rows);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw RuntimeError(path.string() + ": cannot write EXR: " + e.what());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw RuntimeError(path.string() + ": cannot rename temp file into place: " + ec.message());
}

RangeImageRecord read_range_exr(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": file not found");
  check_file_size(path);
  try {
    Imf::InputFile file(path.c_str());
    const auto dw = file.header().dataWindow();
    RangeImageRecord im;
    im.cols = dw.max.x - dw.min.x + 1;
    im.rows = dw.max.y - dw.min.y + 1;
    if (im.cols <= 0 || im.rows <= 0 || static_cast<long>(im.cols) * im.rows > (1L << 28))
      throw InputError(path.string() + ": implausible image size");
    const size_t n = static_cast<size_t>(im.rows) * static_cast<size_t>(im.cols);
    im.range.assign(n, 0.0f);
    im.intensity.assign(n, 0.0f);
    im.label.assign(n, 0.0f);
    Imf::FrameBuffer fb;
    const size_t xs = sizeof(float), ys = sizeof(float) * static_cast<size_t>(im.cols);
    const long origin = static_cast<long>(dw.min.x) + static_cast<long>(dw.min.y) * im.cols;
    for (auto& [name, data] : {std::pair<const char*, std::vector<float>*>{"range", &im.range},
                               {"intensity", &im.intensity},
                               {"label", &im.label}}) {
      if (!file.header().channels().findChannel(name))
        throw InputError(path.string() + ": EXR has no '" + name + "' channel");
      fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(data->data() - origin), xs, ys));
    }
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    // Ranges are >= 0 (0 = no return), labels small non-negative integers, nothing NaN.
    for (size_t i = 0; i < n; ++i) {
      const float r = im.range[i], v = im.intensity[i], l = im.label[i];
      if (!std::isfinite(r) || r < 0 || !std::isfinite(v) || !(l >= 0 && l <= 65535 && l == std::floor(l)))
        throw InputError(path.string() + ": pixel (row " + std::to_string(i / static_cast<size_t>(im.cols)) +
                         ", column " + std::to_string(i % static_cast<size_t>(im.cols)) +
                         "): range, intensity or label is NaN, infinite or out of range");
    }
    return im;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string() + ": malformed EXR: " + e.what());
  }
}

}  // namespace bml::dataset
