#pragma once
// NumPy .npy arrays and .npz archives (zip of .npy members), read strictly and
// written atomically. Supported dtypes: b1 u1 i1 u2 i2 u4 i4 u8 i8 f4 f8 with
// byte order '<', '>', '|' or '=', plus fixed-width text (Sn, Un) read by
// as_string(). Every fault in a file (bad magic, version, header dict, dtype,
// shape vs. size, truncation, NaN/Inf when refused) is a one-line
// bml::InputError "origin: what is wrong", origin being "file.npy" or
// "file.npz: member.npy".
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace bml::npy {

// Whether non-finite values are acceptable when converting to doubles.
enum class Finite { kAllow, kRequire };

// One n-dimensional array as stored: raw bytes in file order.
struct Array {
  std::string dtype;          // numpy descr, e.g. "<f8", "|u1", "|b1"
  std::vector<size_t> shape;  // empty = scalar
  bool fortran = false;       // column-major storage
  std::vector<uint8_t> bytes;
  std::string origin;  // where it came from, for error messages

  // Number of elements (product of the shape; 1 for a scalar).
  size_t size() const;
  // Bytes per element of dtype.
  size_t item_size() const;
  // Kind character of dtype: 'f', 'i', 'u', 'b', 'S' or 'U'.
  char kind() const;

  // All elements as doubles in C (row-major) order, whatever the stored order.
  std::vector<double> as_double(Finite finite = Finite::kRequire) const;
  // All elements as int64 in C order; floats must be integral, u8 must fit.
  std::vector<int64_t> as_int64() const;
  // The text of a one-element S or U array (non-ASCII characters become '?').
  std::string as_string() const;
  // Throws InputError unless the shape equals `expected` (-1 = any extent).
  void require_shape(const std::vector<long>& expected) const;
  // "(6890, 3, 10)".
  std::string shape_str() const;

  // Little-endian arrays made from C-order data.
  static Array from_double(std::vector<size_t> shape, const std::vector<double>& data);
  static Array from_float(std::vector<size_t> shape, const std::vector<float>& data);
  static Array from_int64(std::vector<size_t> shape, const std::vector<int64_t>& data);
  static Array from_uint32(std::vector<size_t> shape, const std::vector<uint32_t>& data);
};

using Archive = std::map<std::string, Array>;

// Parses the bytes of one .npy file; `origin` names it in errors.
Array parse_npy(std::string_view bytes, const std::string& origin);
// The bytes of a version 1.0 .npy file for `array`.
std::string to_npy_bytes(const Array& array);

Array load_npy(const std::filesystem::path& path);
// Members by name without the ".npy" suffix.
Archive load_npz(const std::filesystem::path& path);

// Written to a temporary file then renamed into place.
void save_npy(const std::filesystem::path& path, const Array& array);
// Members are stored uncompressed as "<name>.npy", like numpy.savez.
void save_npz(const std::filesystem::path& path, const Archive& arrays);

// The member `name` of `archive`, or InputError "origin: missing array 'name'".
const Array& require(const Archive& archive, const std::string& name, const std::string& origin);

}  // namespace bml::npy
