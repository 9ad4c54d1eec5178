#include "bml/core/npy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "bml/core/error.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

using bml::npy::Array;
using bml::npy::Finite;

// A .npy file by hand: magic, version, little-endian header length, dict, data.
std::string make_npy(const std::string& dict, const std::string& data, int major = 1) {
  std::string h = dict;
  h.push_back('\n');
  std::string out = "\x93NUMPY";
  out.push_back(static_cast<char>(major));
  out.push_back('\0');
  const size_t len = h.size();
  out.push_back(static_cast<char>(len & 0xff));
  out.push_back(static_cast<char>((len >> 8) & 0xff));
  if (major >= 2) {
    out.push_back('\0');
    out.push_back('\0');
  }
  return out + h + data;
}

template <class T>
std::string raw(std::initializer_list<T> values) {
  std::string s;
  for (T v : values) s.append(reinterpret_cast<const char*>(&v), sizeof(T));
  return s;
}

// The message of the InputError thrown by f, or "" if none.
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const bml::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Npy, ParsesHandWrittenV1) {
  const auto a = bml::npy::parse_npy(
      make_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }", raw<double>({1, 2, 3, 4})),
      "x.npy");
  EXPECT_EQ(a.dtype, "<f8");
  ASSERT_EQ(a.shape.size(), 2u);
  EXPECT_EQ(a.as_double(), (std::vector<double>{1, 2, 3, 4}));
}

TEST(Npy, FortranOrderIsReturnedInCOrder) {
  // Column-major storage of [[1, 2, 3], [4, 5, 6]].
  const auto a = bml::npy::parse_npy(make_npy("{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3), }",
                                              raw<int32_t>({1, 4, 2, 5, 3, 6})),
                                     "f.npy");
  EXPECT_EQ(a.as_int64(), (std::vector<int64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(a.as_double(), (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

TEST(Npy, BigEndianUnsignedBoolAndVersion3) {
  std::string be;
  for (uint16_t v : {uint16_t{1}, uint16_t{258}}) {
    be.push_back(static_cast<char>(v >> 8));
    be.push_back(static_cast<char>(v & 0xff));
  }
  const auto a = bml::npy::parse_npy(
      make_npy("{\"descr\": \">u2\", \"fortran_order\": False, \"shape\": (2,)}", be, 3), "b.npy");
  EXPECT_EQ(a.as_int64(), (std::vector<int64_t>{1, 258}));
  const auto b = bml::npy::parse_npy(
      make_npy("{'descr': '|b1', 'fortran_order': False, 'shape': (3,), }", std::string("\1\0\1", 3)),
      "b.npy");
  EXPECT_EQ(b.as_double(), (std::vector<double>{1, 0, 1}));
  const auto c = bml::npy::parse_npy(
      make_npy("{'descr': '<i8', 'fortran_order': False, 'shape': (), }", raw<int64_t>({-7})), "c.npy");
  EXPECT_EQ(c.size(), 1u);
  EXPECT_EQ(c.as_int64(), (std::vector<int64_t>{-7}));
}

TEST(Npy, ReadsFixedWidthText) {
  // np.array('male') is '<U4': UTF-32 little-endian.
  std::string u;
  for (char c : std::string("male")) u += std::string(1, c) + std::string(3, '\0');
  const auto a =
      bml::npy::parse_npy(make_npy("{'descr': '<U4', 'fortran_order': False, 'shape': (), }", u), "g.npy");
  EXPECT_EQ(a.as_string(), "male");
  EXPECT_NE(input_error([&] { a.as_double(); }).find("holds text"), std::string::npos);
  const auto b = bml::npy::parse_npy(
      make_npy("{'descr': '|S6', 'fortran_order': False, 'shape': (), }", std::string("smpl\0\0", 6)),
      "s.npy");
  EXPECT_EQ(b.as_string(), "smpl");
}

TEST(Npy, RefusesMalformedHeaders) {
  const std::string d8 = raw<double>({1, 2});
  const std::string good = "{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }";
  auto parse = [](const std::string& bytes) { bml::npy::parse_npy(bytes, "bad.npy"); };
  EXPECT_NE(input_error([&] { parse("PK\3\4 not numpy"); }).find("bad.npy: not a .npy file"),
            std::string::npos);
  std::string v4 = make_npy(good, d8);
  v4[6] = 4;
  EXPECT_NE(input_error([&] { parse(v4); }).find("unsupported .npy version 4.0"), std::string::npos);
  std::string huge = make_npy(good, d8);
  huge[8] = '\xff';
  huge[9] = '\xff';
  EXPECT_NE(input_error([&] { parse(huge); }).find("truncated header"), std::string::npos);
  EXPECT_NE(input_error([&] { parse(make_npy("{'descr': '<f8', 'shape': (2,), }", d8)); }).find("lacks"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse(make_npy("{'descr': '<f8', 'fortran_order': Maybe, 'shape': (2,), }", d8));
            }).find("expected True or False"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse(make_npy("{'descr': '<c16', 'fortran_order': False, 'shape': (1,), }", d8));
            }).find("unsupported dtype '<c16'"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse(make_npy("{'descr': '<f8', 'fortran_order': False, 'shape': (2,-1), }", d8));
            }).find("non-negative integer"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse(make_npy("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }", d8));
            }).find("unsupported dtype '|O'"),
            std::string::npos);
  EXPECT_NE(input_error([&] { parse(make_npy(good + " junk", d8)); }).find("trailing characters"),
            std::string::npos);
  EXPECT_NE(input_error([&] {
              parse(
                  make_npy("{'descr': '<f8', 'fortran_order': False, 'shape': "
                           "(99999999999, 99999999999, 99999999999), }",
                           d8));
            }).find("overflows"),
            std::string::npos);
}

TEST(Npy, ChecksDataSizeAgainstShape) {
  const std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (3,), }";
  const std::string msg = input_error([&] {
    bml::npy::parse_npy(make_npy(dict, raw<double>({1, 2})), "p.npy");
  });
  EXPECT_EQ(msg, "p.npy: truncated data (expected 24 bytes, got 16)");
  EXPECT_NE(input_error([&] {
              bml::npy::parse_npy(make_npy(dict, raw<double>({1, 2, 3, 4})), "p.npy");
            }).find("trailing data"),
            std::string::npos);
}

TEST(Npy, NonFiniteValuesAreRefusedWhenAsked) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto a = bml::npy::parse_npy(make_npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }",
                                              raw<float>({1.0f, static_cast<float>(nan)})),
                                     "n.npy");
  EXPECT_NE(input_error([&] { a.as_double(); }).find("n.npy: non-finite value at element 1"),
            std::string::npos);
  EXPECT_TRUE(std::isnan(a.as_double(Finite::kAllow)[1]));
  EXPECT_NE(input_error([&] { a.as_int64(); }).find("non-integer"), std::string::npos);
  EXPECT_NE(input_error([&] { a.require_shape({3}); }).find("shape (2,) where (3,) is expected"),
            std::string::npos);
}

TEST(Npz, RoundTripsEveryWrittenDtype) {
  const auto dir = bml::test::scratch_dir();
  bml::npy::Archive in;
  in["poses"] = Array::from_double({2, 3}, {0.5, -1, 2, 3e-9, 4, 1e300});
  in["f"] = Array::from_uint32({1, 3}, {0, 1, 4000000000u});
  in["kintree_table"] = Array::from_int64({2, 2}, {-1, 0, 0, 1});
  in["fps"] = Array::from_float({}, {120.0f});
  const auto path = dir / "clip.npz";
  bml::npy::save_npz(path, in);
  const auto out = bml::npy::load_npz(path);
  ASSERT_EQ(out.size(), 4u);
  EXPECT_EQ(out.at("poses").as_double(), in["poses"].as_double());
  EXPECT_EQ(out.at("f").as_int64(), (std::vector<int64_t>{0, 1, 4000000000ll}));
  EXPECT_EQ(out.at("kintree_table").dtype, "<i8");
  EXPECT_EQ(out.at("kintree_table").as_int64(), (std::vector<int64_t>{-1, 0, 0, 1}));
  EXPECT_EQ(out.at("fps").as_double(), (std::vector<double>{120.0}));
  EXPECT_EQ(out.at("poses").origin, path.string() + ": poses.npy");

  // Single .npy files too.
  bml::npy::save_npy(dir / "p.npy", in["poses"]);
  EXPECT_EQ(bml::npy::load_npy(dir / "p.npy").as_double(), in["poses"].as_double());
}

TEST(Npz, RefusesBrokenArchives) {
  const auto dir = bml::test::scratch_dir();
  bml::npy::Archive in;
  in["poses"] = Array::from_double({100, 72}, std::vector<double>(7200, 0.25));
  const auto path = dir / "ok.npz";
  bml::npy::save_npz(path, in);
  std::ifstream f(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());

  // Cut in half: the central directory is gone.
  {
    std::ofstream o(dir / "half.npz", std::ios::binary);
    o.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  const std::string half = input_error([&] { bml::npy::load_npz(dir / "half.npz"); });
  EXPECT_NE(half.find("half.npz: not a readable .npz (zip) archive"), std::string::npos) << half;

  // Flip data bytes inside the stored member: the CRC check must catch it.
  std::string corrupt = bytes;
  corrupt[200] ^= 0x5a;
  corrupt[201] ^= 0x5a;
  {
    std::ofstream o(dir / "crc.npz", std::ios::binary);
    o.write(corrupt.data(), static_cast<std::streamsize>(corrupt.size()));
  }
  const std::string crc = input_error([&] { bml::npy::load_npz(dir / "crc.npz"); });
  EXPECT_NE(crc.find("crc.npz: poses.npy"), std::string::npos) << "[" << crc << "]";

  EXPECT_NE(input_error([&] { bml::npy::load_npz(dir / "absent.npz"); }).find("absent.npz"),
            std::string::npos);
  const auto archive = bml::npy::load_npz(path);
  EXPECT_EQ(input_error([&] { bml::npy::require(archive, "trans", "ok.npz"); }),
            "ok.npz: missing array 'trans'");
}

}  // namespace
