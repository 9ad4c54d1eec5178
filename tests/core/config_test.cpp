#include "bml/core/config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "bml/testsupport/shared_data.hpp"

namespace {

using bml::cfg::doc;

struct Noise {
  bool enabled = true;
  double sigma = 0.01;
  template <class V>
  void visit(V& v) {
    v.field("enabled", enabled, doc("apply range noise"));
    v.field("sigma", sigma, doc("range noise sigma").range(0, 1).in("m"));
  }
};

struct Occluder {
  std::string kind = "box";
  std::vector<double> size{1, 1, 1};
  template <class V>
  void visit(V& v) {
    v.field("kind", kind, doc("shape").one_of({"box", "wall", "pillar"}));
    v.field("size", size, doc("extent").at_least(0).in("m"));
  }
};

struct Config {
  int columns = 1024;
  uint64_t seed = 7;
  std::string name = "os1";
  bml::cfg::FilePath mesh;
  Noise noise;
  std::vector<Occluder> occluders;
  template <class V>
  void visit(V& v) {
    v.field("columns", columns, doc("columns per revolution").range(1, 8192));
    v.field("seed", seed, doc("master seed"));
    v.field("name", name, doc("sensor name"));
    v.field("mesh", mesh, doc("asset file").existing());
    v.section("noise", noise, "noise model");
    v.list("occluders", occluders, "static occluders");
  }
};

std::filesystem::path write(const std::filesystem::path& dir, const std::string& name,
                            const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::string load_error(const std::filesystem::path& file, std::vector<std::string> overrides = {}) {
  Config c;
  try {
    bml::cfg::load(file, overrides, c);
  } catch (const bml::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ReadsValuesListsAndSections) {
  const auto dir = bml::test::scratch_dir();
  write(dir, "body.obj", "v 0 0 0\n");
  const auto f = write(dir, "a.yaml",
                       "columns: 2048\nname: os2\nmesh: body.obj\nnoise:\n  sigma: 0.02\n"
                       "occluders:\n  - {kind: wall, size: [2, 0.1, 1]}\n  - kind: pillar\n");
  Config c;
  bml::cfg::load(f, {}, c);
  EXPECT_EQ(c.columns, 2048);
  EXPECT_EQ(c.name, "os2");
  EXPECT_EQ(c.mesh.resolved, (dir / "body.obj").lexically_normal());
  EXPECT_DOUBLE_EQ(c.noise.sigma, 0.02);
  EXPECT_TRUE(c.noise.enabled);
  ASSERT_EQ(c.occluders.size(), 2u);
  EXPECT_EQ(c.occluders[0].kind, "wall");
  EXPECT_EQ(c.occluders[0].size, (std::vector<double>{2, 0.1, 1}));
  EXPECT_EQ(c.occluders[1].size, (std::vector<double>{1, 1, 1}));
}

TEST(Config, TypoInKeyIsLocatedWithSuggestion) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "typo.yaml", "columns: 10\nnoise:\n  sigmaa: 0.1\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("typo.yaml:3:"), std::string::npos) << err;
  EXPECT_NE(err.find("noise.sigmaa: unknown key (did you mean 'sigma'?)"), std::string::npos) << err;
}

TEST(Config, StringWhereNumberBelongsIsLocated) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "type.yaml", "columns: many\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("type.yaml:1:10: columns: expected an integer, got 'many'"), std::string::npos) << err;
}

TEST(Config, OutOfRangeAndBadChoiceAndWrongShape) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "r.yaml", "columns: 0\noccluders:\n  - kind: tree\nnoise: 3\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("r.yaml:1:10: columns: value 0 is out of range [1, 8192]"), std::string::npos) << err;
  EXPECT_NE(err.find("occluders.0.kind: 'tree' is not one of: box, wall, pillar"), std::string::npos) << err;
  EXPECT_NE(err.find("r.yaml:4:8: noise: expected a map, got a value"), std::string::npos) << err;
}

TEST(Config, MissingAssetFileIsLocated) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "m.yaml", "mesh: nowhere/body.obj\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("m.yaml:1:7: mesh: file not found:"), std::string::npos) << err;
}

TEST(Config, IntegerRejectsFractionAndNegativeSeed) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "i.yaml", "columns: 1.5\nseed: -3\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("columns: expected an integer, got '1.5'"), std::string::npos) << err;
  EXPECT_NE(err.find("seed: expected a non-negative integer, got '-3'"), std::string::npos) << err;
}

TEST(Config, DefaultsIncludesMergeInOrder) {
  const auto dir = bml::test::scratch_dir();
  std::filesystem::create_directories(dir / "base");
  write(dir / "base", "sensor.yaml", "columns: 512\nnoise:\n  sigma: 0.05\n  enabled: false\n");
  const auto f = write(dir, "top.yaml", "defaults: [base/sensor.yaml]\nnoise:\n  sigma: 0.03\n");
  Config c;
  bml::cfg::load(f, {}, c);
  EXPECT_EQ(c.columns, 512);
  EXPECT_DOUBLE_EQ(c.noise.sigma, 0.03);
  EXPECT_FALSE(c.noise.enabled);
}

TEST(Config, IncludeErrorsPointIntoTheIncludedFile) {
  const auto dir = bml::test::scratch_dir();
  write(dir, "base.yaml", "colums: 512\n");
  const auto f = write(dir, "top.yaml", "defaults: base.yaml\n");
  const std::string err = load_error(f);
  EXPECT_NE(err.find("base.yaml:1:1: colums: unknown key (did you mean 'columns'?)"), std::string::npos)
      << err;
  const auto g = write(dir, "missing.yaml", "defaults: [nope.yaml]\n");
  EXPECT_NE(load_error(g).find("missing.yaml:1:12: cannot open config file"), std::string::npos)
      << load_error(g);
  const auto h = write(dir, "cycle.yaml", "defaults: [cycle.yaml]\n");
  EXPECT_NE(load_error(h).find("include cycle"), std::string::npos);
}

TEST(Config, CommandLineOverrides) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "o.yaml", "columns: 512\noccluders:\n  - kind: wall\n");
  Config c;
  bml::cfg::load(f, {"columns=2048", "noise.sigma=0.2", "occluders.0.kind=pillar"}, c);
  EXPECT_EQ(c.columns, 2048);
  EXPECT_DOUBLE_EQ(c.noise.sigma, 0.2);
  EXPECT_EQ(c.occluders[0].kind, "pillar");
  const std::string err = load_error(f, {"colums=3"});
  EXPECT_NE(err.find("--set colums=3: colums: unknown key"), std::string::npos) << err;
  EXPECT_NE(load_error(f, {"columns"}).find("expected key.path=value"), std::string::npos);
  EXPECT_NE(load_error(f, {"occluders.5.kind=box"}).find("not an index"), std::string::npos);
}

TEST(Config, SyntaxErrorAndDuplicateKeyAreLocated) {
  const auto dir = bml::test::scratch_dir();
  const auto f = write(dir, "s.yaml", "columns: [1, 2\n");
  EXPECT_NE(load_error(f).find("s.yaml:"), std::string::npos);
  EXPECT_NE(load_error(f).find("YAML syntax error"), std::string::npos);
  const auto g = write(dir, "d.yaml", "columns: 1\ncolumns: 2\n");
  EXPECT_NE(load_error(g).find("d.yaml:2:1: duplicate key 'columns'"), std::string::npos) << load_error(g);
}

TEST(Config, WriteRoundTripsTheResolvedConfig) {
  const auto dir = bml::test::scratch_dir();
  write(dir, "x.obj", "");
  const auto f = write(dir, "w.yaml", "name: '123'\nmesh: x.obj\noccluders:\n  - kind: wall\n");
  Config c;
  bml::cfg::load(f, {}, c);
  const std::string yaml = bml::cfg::to_yaml(bml::cfg::write(c));
  const auto g = write(dir, "w2.yaml", yaml);
  Config d;
  bml::cfg::load(g, {}, d);
  EXPECT_EQ(d.name, "123");
  EXPECT_EQ(d.columns, c.columns);
  EXPECT_EQ(d.occluders.size(), 1u);
  EXPECT_EQ(d.occluders[0].kind, "wall");
  EXPECT_EQ(bml::cfg::to_yaml(bml::cfg::write(d)), yaml);
}

TEST(Config, DescribeListsEveryField) {
  Config c;
  const std::string d = bml::cfg::describe(c);
  for (const char* key : {"columns", "seed", "noise.sigma", "occluders[].kind", "occluders[].size"})
    EXPECT_NE(d.find(key), std::string::npos) << key << "\n" << d;
  EXPECT_NE(d.find("[0, 1]"), std::string::npos);
}

}  // namespace
