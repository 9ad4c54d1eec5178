// The soak run (slow label): 10k frames generated in one process keep the resident memory
// within 10 % of its size after warm-up.
#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "bml/core/files.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace {

TEST(Soak, TenThousandFramesKeepResidentMemoryFlat) {
  const auto dir = bml::test::scratch_dir();
  const auto json_file = dir / "soak.json";
  const std::string cmd = std::string(BML_BMLICAP) + " --log-level warn bench soak --json " + json_file.string() +
                          " > " + (dir / "soak.log").string() + " 2>&1 </dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << bml::read_file(dir / "soak.log");
  const auto report = nlohmann::json::parse(bml::read_file(json_file));
  double frames = 0, growth = 0;
  for (const auto& f : report.at("figures")) {
    if (f.at("name") == "soak: frames generated") frames = f.at("value");
    if (f.at("name") == "soak: RSS growth (peak / after warm-up)") growth = f.at("value");
  }
  EXPECT_EQ(frames, 10000.0);
  EXPECT_GT(growth, 0.99);
  EXPECT_LE(growth, 1.10) << bml::read_file(dir / "soak.log");
}

}  // namespace
