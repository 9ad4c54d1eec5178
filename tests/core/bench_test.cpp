#include "bml/core/bench.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

TEST(Bench, ReportWritesEveryFigureAsJson) {
  const auto dir = bml::test::scratch_dir();
  bml::bench::Report r("demo");
  r.add("plain", 3.5, "ms");
  r.compare("fast", 10.0, "slow", 2.0, "Mrays/s", true);
  r.compare("time", 2.0, "naive", 8.0, "us", false);
  std::ostringstream text;
  r.print(text);
  EXPECT_NE(text.str().find("5.00x"), std::string::npos) << text.str();
  r.write_json(dir / "r.json");
  const auto j = nlohmann::json::parse(bml::read_file(dir / "r.json"));
  ASSERT_EQ(j["figures"].size(), 3u);
  EXPECT_EQ(j["figures"][0]["unit"], "ms");
  EXPECT_DOUBLE_EQ(j["figures"][1]["ratio"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(j["figures"][2]["ratio"].get<double>(), 4.0);
  EXPECT_EQ(j["figures"][2]["reference_name"], "naive");
}

TEST(Bench, SecondsPerCallMeasuresWork) {
  volatile double sink = 0;
  const double t = bml::bench::seconds_per_call(
      "spin",
      [&] {
        for (int i = 0; i < 1000; ++i) sink = sink + i;
      },
      0.01, 1);
  EXPECT_GT(t, 0.0);
  EXPECT_LT(t, 1.0);
}
