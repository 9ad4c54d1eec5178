#include "bml/core/npy.hpp"

#include <zip.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "bml/core/error.hpp"
#include "bml/core/limits.hpp"
#include "bml/core/files.hpp"

namespace bml::npy {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
// Upper bound on a header dict; numpy itself warns above 10 KB.
constexpr size_t kMaxHeader = 1 << 20;

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  throw InputError(origin + ": " + what);
}

// Element layout decoded from a descr string such as "<f8".
struct Dtype {
  char order = '<';  // '<' little, '>' big
  char kind = 'f';
  size_t size = 8;
};

Dtype decode_dtype(const std::string& descr, const std::string& origin) {
  if (descr.size() < 3) fail(origin, "unsupported dtype '" + descr + "'");
  Dtype d;
  const char order = descr[0];
  if (order != '<' && order != '>' && order != '|' && order != '=')
    fail(origin, "unsupported byte order in dtype '" + descr + "'");
  d.order = (order == '>') ? '>' : '<';
  d.kind = descr[1];
  const std::string digits = descr.substr(2);
  if (digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos || digits[0] == '0')
    fail(origin, "unsupported dtype '" + descr + "'");
  const size_t n = std::stoul(digits);
  // Fixed-width strings (bytes 'S', UTF-32 'U') are kept as raw characters.
  if (d.kind == 'S' || d.kind == 'U') {
    d.size = d.kind == 'U' ? 4 * n : n;
    return d;
  }
  d.size = n;
  const bool ok = (d.kind == 'f' && (n == 4 || n == 8)) ||
                  ((d.kind == 'i' || d.kind == 'u') && (n == 1 || n == 2 || n == 4 || n == 8)) ||
                  (d.kind == 'b' && n == 1);
  if (!ok) fail(origin, "unsupported dtype '" + descr + "'");
  return d;
}

// Refuses string dtypes where numbers are asked for.
void require_numeric(const Dtype& d, const std::string& descr, const std::string& origin) {
  if (d.kind == 'S' || d.kind == 'U')
    fail(origin, "dtype '" + descr + "' holds text where numbers are expected");
}

// Reads `n` bytes at `p` as an unsigned integer of the given byte order.
uint64_t load_uint(const uint8_t* p, size_t n, char order) {
  uint64_t v = 0;
  for (size_t i = 0; i < n; ++i) {
    const size_t k = (order == '<') ? n - 1 - i : i;
    v = (v << 8) | p[k];
  }
  return v;
}

// Element `i` of raw data as a double.
double element_double(const uint8_t* base, size_t i, const Dtype& d) {
  const uint64_t raw = load_uint(base + i * d.size, d.size, d.order);
  switch (d.kind) {
    case 'f':
      if (d.size == 4) {
        const uint32_t r32 = static_cast<uint32_t>(raw);
        float f;
        std::memcpy(&f, &r32, 4);
        return f;
      } else {
        double f;
        std::memcpy(&f, &raw, 8);
        return f;
      }
    case 'i': {
      const int shift = static_cast<int>(64 - 8 * d.size);
      return static_cast<double>(static_cast<int64_t>(raw << shift) >> shift);
    }
    case 'b':
      return raw != 0 ? 1.0 : 0.0;
    default:
      return static_cast<double>(raw);
  }
}

// Maps C-order index `c` to the storage index of a Fortran-order array.
size_t fortran_index(size_t c, const std::vector<size_t>& shape) {
  size_t f = 0;
  size_t stride = 1;
  std::vector<size_t> idx(shape.size());
  for (size_t k = shape.size(); k-- > 0;) {
    idx[k] = c % shape[k];
    c /= shape[k];
  }
  for (size_t k = 0; k < shape.size(); ++k) {
    f += idx[k] * stride;
    stride *= shape[k];
  }
  return f;
}

// Strict reader of numpy's header dict: {'descr': '<f8', 'fortran_order': False, 'shape': (3,), }
class HeaderParser {
 public:
  HeaderParser(std::string_view text, std::string origin) : text_(text), origin_(std::move(origin)) {}

  void parse(Array& out) {
    bool seen_descr = false, seen_order = false, seen_shape = false;
    skip_space();
    expect('{');
    while (true) {
      skip_space();
      if (peek() == '}') break;
      const std::string key = parse_string();
      skip_space();
      expect(':');
      skip_space();
      if (key == "descr") {
        if (peek() == '[') error("structured dtypes are not supported");
        out.dtype = parse_string();
        seen_descr = true;
      } else if (key == "fortran_order") {
        out.fortran = parse_bool();
        seen_order = true;
      } else if (key == "shape") {
        out.shape = parse_shape();
        seen_shape = true;
      } else {
        error("unexpected header key '" + key + "'");
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != '}') error("expected ',' or '}' in header");
    }
    ++pos_;
    if (!seen_descr || !seen_order || !seen_shape)
      error("header lacks one of 'descr', 'fortran_order', 'shape'");
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\n' || text_[pos_] == '\0')) ++pos_;
    if (pos_ != text_.size()) error("trailing characters after header dict");
  }

 private:
  [[noreturn]] void error(const std::string& what) const {
    fail(origin_, "header: " + what + " (at character " + std::to_string(pos_) + ")");
  }
  char peek() const {
    if (pos_ >= text_.size()) error("header dict ends early");
    return text_[pos_];
  }
  void expect(char c) {
    if (peek() != c) error(std::string("expected '") + c + "'");
    ++pos_;
  }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
  }
  std::string parse_string() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') error("expected a quoted string");
    ++pos_;
    const size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) error("unterminated string");
    std::string s(text_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return s;
  }
  bool parse_bool() {
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    error("expected True or False");
  }
  std::vector<size_t> parse_shape() {
    std::vector<size_t> shape;
    expect('(');
    while (true) {
      skip_space();
      if (peek() == ')') break;
      if (peek() < '0' || peek() > '9') error("expected a non-negative integer in shape");
      uint64_t v = 0;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
        if (v > (std::numeric_limits<uint64_t>::max() - 9) / 10) error("shape extent overflows");
        v = v * 10 + static_cast<uint64_t>(text_[pos_++] - '0');
      }
      if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;
      shape.push_back(static_cast<size_t>(v));
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != ')') error("expected ',' or ')' in shape");
    }
    ++pos_;
    return shape;
  }

  std::string_view text_;
  std::string origin_;
  size_t pos_ = 0;
};

// Product of extents, refusing overflow.
size_t checked_product(const std::vector<size_t>& shape, size_t item, const std::string& origin) {
  size_t n = item;
  for (size_t e : shape) {
    if (e != 0 && n > std::numeric_limits<size_t>::max() / e) fail(origin, "shape overflows");
    n *= e;
  }
  return n;
}

// CRC-32 (IEEE, as in zip), since libzip does not verify stored members on read.
uint32_t crc32(std::string_view bytes) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

struct ZipCloser {
  void operator()(zip_t* z) const {
    if (z) zip_discard(z);
  }
};

template <class T>
Array from_values(std::vector<size_t> shape, const std::vector<T>& data, const char* descr) {
  Array a;
  a.dtype = descr;
  a.shape = std::move(shape);
  if (a.size() != data.size())
    throw RuntimeError("npy: " + std::to_string(data.size()) + " values for shape " + a.shape_str());
  a.bytes.resize(data.size() * sizeof(T));
  // The host is little-endian (x86-64/aarch64), matching the '<' descr.
  if (!data.empty()) std::memcpy(a.bytes.data(), data.data(), a.bytes.size());
  a.origin = "(in memory)";
  return a;
}

}  // namespace

size_t Array::size() const {
  size_t n = 1;
  for (size_t e : shape) n *= e;
  return n;
}

size_t Array::item_size() const {
  return decode_dtype(dtype, origin).size;
}
char Array::kind() const {
  return decode_dtype(dtype, origin).kind;
}

std::string Array::shape_str() const {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

std::vector<double> Array::as_double(Finite finite) const {
  const Dtype d = decode_dtype(dtype, origin);
  require_numeric(d, dtype, origin);
  const size_t n = size();
  if (bytes.size() != n * d.size) fail(origin, "data size does not match shape " + shape_str());
  std::vector<double> out(n);
  const bool remap = fortran && shape.size() > 1;
  for (size_t i = 0; i < n; ++i) {
    const size_t src = remap ? fortran_index(i, shape) : i;
    out[i] = element_double(bytes.data(), src, d);
    if (finite == Finite::kRequire && !std::isfinite(out[i]))
      fail(origin, "non-finite value at element " + std::to_string(i));
  }
  return out;
}

std::vector<int64_t> Array::as_int64() const {
  const Dtype d = decode_dtype(dtype, origin);
  require_numeric(d, dtype, origin);
  const size_t n = size();
  if (bytes.size() != n * d.size) fail(origin, "data size does not match shape " + shape_str());
  std::vector<int64_t> out(n);
  const bool remap = fortran && shape.size() > 1;
  for (size_t i = 0; i < n; ++i) {
    const size_t src = remap ? fortran_index(i, shape) : i;
    if (d.kind == 'i' || d.kind == 'u' || d.kind == 'b') {
      const uint64_t raw = load_uint(bytes.data() + src * d.size, d.size, d.order);
      if (d.kind == 'i') {
        const int shift = static_cast<int>(64 - 8 * d.size);
        out[i] = static_cast<int64_t>(raw << shift) >> shift;
      } else {
        if (raw > static_cast<uint64_t>(std::numeric_limits<int64_t>::max()))
          fail(origin, "value at element " + std::to_string(i) + " does not fit int64");
        out[i] = static_cast<int64_t>(raw);
      }
    } else {
      const double v = element_double(bytes.data(), src, d);
      if (!std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 9.0e18)
        fail(origin, "non-integer value at element " + std::to_string(i));
      out[i] = static_cast<int64_t>(v);
    }
  }
  return out;
}

std::string Array::as_string() const {
  const Dtype d = decode_dtype(dtype, origin);
  if (d.kind != 'S' && d.kind != 'U') fail(origin, "dtype '" + dtype + "' is not text");
  if (size() != 1) fail(origin, "expected one string, found shape " + shape_str());
  if (bytes.size() != d.size) fail(origin, "data size does not match shape " + shape_str());
  std::string out;
  const size_t step = d.kind == 'U' ? 4 : 1;
  for (size_t i = 0; i < d.size; i += step) {
    const uint64_t c = load_uint(bytes.data() + i, step, d.order);
    if (c == 0) break;
    out.push_back(c < 128 ? static_cast<char>(c) : '?');
  }
  return out;
}

void Array::require_shape(const std::vector<long>& expected) const {
  bool ok = expected.size() == shape.size();
  for (size_t i = 0; ok && i < shape.size(); ++i)
    ok = expected[i] < 0 || static_cast<size_t>(expected[i]) == shape[i];
  if (ok) return;
  std::string want = "(";
  for (size_t i = 0; i < expected.size(); ++i) {
    if (i) want += ", ";
    want += expected[i] < 0 ? std::string("N") : std::to_string(expected[i]);
  }
  if (expected.size() == 1) want += ",";
  fail(origin, "shape " + shape_str() + " where " + want + ")" + " is expected");
}

Array Array::from_double(std::vector<size_t> shape, const std::vector<double>& data) {
  return from_values(std::move(shape), data, "<f8");
}
Array Array::from_float(std::vector<size_t> shape, const std::vector<float>& data) {
  return from_values(std::move(shape), data, "<f4");
}
Array Array::from_int64(std::vector<size_t> shape, const std::vector<int64_t>& data) {
  return from_values(std::move(shape), data, "<i8");
}
Array Array::from_uint32(std::vector<size_t> shape, const std::vector<uint32_t>& data) {
  return from_values(std::move(shape), data, "<u4");
}

Array parse_npy(std::string_view bytes, const std::string& origin) {
  // Magic, version, header length.
  if (bytes.size() < kMagicSize + 2 || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0)
    fail(origin, "not a .npy file (bad magic)");
  const uint8_t major = static_cast<uint8_t>(bytes[6]);
  const uint8_t minor = static_cast<uint8_t>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0)
    fail(origin, "unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor));
  const size_t len_bytes = major == 1 ? 2 : 4;
  const size_t prefix = kMagicSize + 2 + len_bytes;
  if (bytes.size() < prefix) fail(origin, "truncated header");
  const size_t header_len = load_uint(reinterpret_cast<const uint8_t*>(bytes.data()) + 8, len_bytes, '<');
  if (header_len > kMaxHeader) fail(origin, "header length " + std::to_string(header_len) + " is absurd");
  if (bytes.size() < prefix + header_len)
    fail(origin, "truncated header (expected " + std::to_string(header_len) + " bytes, got " +
                     std::to_string(bytes.size() - prefix) + ")");

  // Header dict, then data whose size must match the shape exactly.
  Array a;
  a.origin = origin;
  HeaderParser(bytes.substr(prefix, header_len), origin).parse(a);
  const Dtype d = decode_dtype(a.dtype, origin);
  const size_t expected = checked_product(a.shape, d.size, origin);
  const size_t got = bytes.size() - prefix - header_len;
  if (got < expected)
    fail(origin,
         "truncated data (expected " + std::to_string(expected) + " bytes, got " + std::to_string(got) + ")");
  if (got > expected)
    fail(origin,
         "trailing data (expected " + std::to_string(expected) + " bytes, got " + std::to_string(got) + ")");
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data()) + prefix + header_len;
  a.bytes.assign(data, data + expected);
  return a;
}

std::string to_npy_bytes(const Array& array) {
  const Dtype d = decode_dtype(array.dtype, array.origin);
  if (array.bytes.size() != checked_product(array.shape, d.size, array.origin))
    throw RuntimeError(array.origin + ": data size does not match shape " + array.shape_str());
  std::string dict = "{'descr': '" + array.dtype +
                     "', 'fortran_order': " + (array.fortran ? "True" : "False") +
                     ", 'shape': " + array.shape_str() + ", }";
  // Pad with spaces so that data starts at a multiple of 64, newline last.
  const size_t unpadded = kMagicSize + 4 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict.push_back('\n');
  if (dict.size() > 0xffff) throw RuntimeError(array.origin + ": header too long for .npy 1.0");
  std::string out(kMagic, kMagicSize);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(dict.size() & 0xff));
  out.push_back(static_cast<char>(dict.size() >> 8));
  out += dict;
  out.append(reinterpret_cast<const char*>(array.bytes.data()), array.bytes.size());
  return out;
}

Array load_npy(const std::filesystem::path& path) {
  return parse_npy(read_file(path), path.string());
}

Archive load_npz(const std::filesystem::path& path) {
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file + ": no such file");
  check_file_size(path);
  int err = 0;
  std::unique_ptr<zip_t, ZipCloser> zip(zip_open(file.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &err));
  if (!zip) {
    zip_error_t ze;
    zip_error_init_with_code(&ze, err);
    const std::string msg = zip_error_strerror(&ze);
    zip_error_fini(&ze);
    throw InputError(file + ": not a readable .npz (zip) archive: " + msg);
  }
  Archive out;
  const zip_int64_t n = zip_get_num_entries(zip.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    zip_stat_t st;
    if (zip_stat_index(zip.get(), static_cast<zip_uint64_t>(i), 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME) ||
        !(st.valid & ZIP_STAT_SIZE))
      throw InputError(file + ": entry " + std::to_string(i) + ": unreadable zip entry");
    const std::string member = st.name;
    const std::string origin = file + ": " + member;
    if (member.size() < 5 || member.compare(member.size() - 4, 4, ".npy") != 0)
      throw InputError(origin + ": not a .npy member");
    if (st.size > (size_t{1} << 34)) throw InputError(origin + ": member is absurdly large");
    zip_file_t* zf = zip_fopen_index(zip.get(), static_cast<zip_uint64_t>(i), 0);
    if (!zf) throw InputError(origin + ": cannot open zip member: " + zip_strerror(zip.get()));
    std::string bytes(static_cast<size_t>(st.size), '\0');
    const zip_int64_t got = zip_fread(zf, bytes.data(), st.size);
    const std::string ferr = got < 0 ? zip_file_strerror(zf) : "";
    zip_fclose(zf);
    if (got < 0) throw InputError(origin + ": corrupt zip member: " + ferr);
    if (static_cast<zip_uint64_t>(got) != st.size)
      throw InputError(origin + ": truncated zip member (expected " + std::to_string(st.size) +
                       " bytes, got " + std::to_string(got) + ")");
    if ((st.valid & ZIP_STAT_CRC) && crc32(bytes) != st.crc)
      throw InputError(origin + ": corrupt zip member (CRC mismatch)");
    out[member.substr(0, member.size() - 4)] = parse_npy(bytes, origin);
  }
  return out;
}

void save_npy(const std::filesystem::path& path, const Array& array) {
  write_file_atomic(path, to_npy_bytes(array));
}

void save_npz(const std::filesystem::path& path, const Archive& arrays) {
  // Build the archive in memory, then write its bytes atomically.
  zip_error_t ze;
  zip_error_init(&ze);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &ze);
  if (!buffer) throw RuntimeError(path.string() + ": cannot create zip buffer");
  zip_t* zip = zip_open_from_source(buffer, ZIP_TRUNCATE, &ze);
  if (!zip) {
    zip_source_free(buffer);
    throw RuntimeError(path.string() + ": cannot create zip archive");
  }
  zip_source_keep(buffer);
  std::vector<std::string> payloads;
  payloads.reserve(arrays.size());
  for (const auto& [name, array] : arrays) {
    payloads.push_back(to_npy_bytes(array));
    const std::string& p = payloads.back();
    zip_source_t* src = zip_source_buffer(zip, p.data(), p.size(), 0);
    const zip_int64_t idx = src ? zip_file_add(zip, (name + ".npy").c_str(), src, ZIP_FL_OVERWRITE) : -1;
    if (idx < 0) {
      if (src) zip_source_free(src);
      zip_discard(zip);
      zip_source_free(buffer);
      throw RuntimeError(path.string() + ": cannot add " + name + ".npy to archive");
    }
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(idx), ZIP_CM_STORE, 0);
    // A fixed timestamp (1980-01-01, the zip epoch) keeps the bytes a pure function of the arrays.
    zip_file_set_mtime(zip, static_cast<zip_uint64_t>(idx), 315532800, 0);
  }
  if (zip_close(zip) != 0) {
    const std::string msg = zip_strerror(zip);
    zip_discard(zip);
    zip_source_free(buffer);
    throw RuntimeError(path.string() + ": cannot finish zip archive: " + msg);
  }
  // Read the finished archive back out of the buffer source.
  std::string bytes;
  zip_stat_t st;
  zip_stat_init(&st);
  if (zip_source_stat(buffer, &st) != 0 || zip_source_open(buffer) != 0) {
    zip_source_free(buffer);
    throw RuntimeError(path.string() + ": cannot read zip buffer");
  }
  bytes.resize(static_cast<size_t>(st.size));
  const zip_int64_t got = zip_source_read(buffer, bytes.data(), st.size);
  zip_source_close(buffer);
  zip_source_free(buffer);
  if (got < 0 || static_cast<zip_uint64_t>(got) != st.size)
    throw RuntimeError(path.string() + ": short read of zip buffer");
  write_file_atomic(path, bytes);
}

const Array& require(const Archive& archive, const std::string& name, const std::string& origin) {
  auto it = archive.find(name);
  if (it == archive.end()) throw InputError(origin + ": missing array '" + name + "'");
  return it->second;
}

}  // namespace bml::npy
