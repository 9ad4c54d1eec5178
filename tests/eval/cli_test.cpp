// The bmlicap binary as a user runs it: exit codes, one-line located errors,
// no output directory left behind by a bad config, and --help everywhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bml/core/files.hpp"
#include "bml/core/npy.hpp"
#include "bml/testsupport/process.hpp"
#include "bml/testsupport/shared_data.hpp"

namespace fs = std::filesystem;

namespace {

using Result = bml::test::CommandResult;

Result bmlicap(const std::string& args) {
  return bml::test::run_command((bml::test::binary_dir() / "bin" / "bmlicap").string() + " " + args);
}

fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

const char* kGood =
    "run:\n  stages: [representation_study]\nmotion:\n  source: synthetic\n  clips: 2\n  frames: 64\n";

TEST(Cli, HelpDescribesEveryCommand) {
  const Result top = bmlicap("--help");
  EXPECT_EQ(top.code, 0);
  for (const char* cmd : {"run", "bench", "inspect", "verify"}) {
    EXPECT_NE(top.output.find(cmd), std::string::npos) << cmd;
    const Result sub = bmlicap(std::string(cmd) + " --help");
    EXPECT_EQ(sub.code, 0) << cmd;
    EXPECT_GT(sub.output.size(), 100u) << cmd;
  }
}

TEST(Cli, UnknownCommandIsUsageError) {
  EXPECT_EQ(bmlicap("frobnicate").code, 2);
}

// --device names cpu, cuda or cuda:N; a device the build or machine lacks exits 2 before any work.
TEST(Cli, DeviceIsCheckedBeforeAnyWork) {
  const Result version = bmlicap("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.output.find("LibTorch "), std::string::npos) << version.output;
  const Result bad = bmlicap("--device gpu inspect config --schema");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--device: 'gpu' is not cpu, cuda or cuda:N"), std::string::npos) << bad.output;
  EXPECT_EQ(bmlicap("--device cpu inspect config --schema").code, 0);
  if (version.output.find("CUDA not available") == std::string::npos) return;
  const auto dir = bml::test::scratch_dir();
  const Result cuda = bmlicap("--device cuda train --data " + (dir / "none").string() + " --out " +
                              (dir / "out").string());
  EXPECT_EQ(cuda.code, 2) << cuda.output;
  EXPECT_NE(cuda.output.find("--device cuda: no CUDA device"), std::string::npos) << cuda.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, TypoInConfigKeyExits2WithLocationAndNoOutput) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "typo.yaml", std::string(kGood) + "representation_study:\n  windw: 16\n");
  const Result r = bmlicap("run " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("typo.yaml:8:3: representation_study.windw: unknown key (did you mean 'window'?)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, StringWhereNumberBelongsExits2WithLocationAndNoOutput) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "type.yaml", std::string(kGood) + "representation_study:\n  window: wide\n");
  const Result r = bmlicap("run " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("type.yaml:8:11: representation_study.window: expected an integer, got 'wide'"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, MissingAssetFileExits2WithLocationAndNoOutput) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg =
      write(dir, "asset.yaml",
            "run:\n  stages: [representation_study]\nmotion:\n  source: bvh\n  file: clips/none.bvh\n");
  const Result r = bmlicap("run " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("asset.yaml:5:9: motion.file: file not found:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, OverrideErrorsAreLocatedOnTheCommandLine) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "ok.yaml", kGood);
  const Result r =
      bmlicap("run " + cfg.string() + " --set motion.clips=lots --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--set motion.clips=lots: motion.clips: expected an integer"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

const char* kSmallScan =
    "dataset:\n  sequences: 1\n  frames: 2\n  slices: 4\nsensor:\n  model: os1-32\n  columns: 256\n";

TEST(Cli, MemoryCapStopsGenerationWithExit1AndNoDataset) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "scan.yaml", kSmallScan);
  const Result r = bmlicap("--max-memory-mb 1 generate --config " + cfg.string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("seq_000000: frame 0: resident memory "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("over the cap of 1.0 MiB (--max-memory-mb)"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, RayCapRefusesTheSensorBeforeAnythingIsWritten) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "scan.yaml", kSmallScan);
  const Result r = bmlicap("generate --config " + cfg.string() + " --set limits.max_rays_per_frame=1000 --out " +
                           (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("limits.max_rays_per_frame: the sensor casts 8192 rays per frame (32 beams x 256 columns x "
                          "1 sub-rays), over the cap of 1000"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const Result frames = bmlicap("generate --config " + cfg.string() + " --set limits.max_frames=1 --out " +
                                (dir / "out").string());
  EXPECT_EQ(frames.code, 2) << frames.output;
  EXPECT_NE(frames.output.find("dataset.frames: 2 frames per sequence, over limits.max_frames 1"), std::string::npos)
      << frames.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, FileCapRefusesALargeInputWithExit2) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "big.yaml", std::string(kGood) + "# " + std::string(1200000, 'x') + "\n");
  EXPECT_EQ(bmlicap("inspect config " + cfg.string()).code, 0);
  const Result r = bmlicap("--max-file-mb 1 inspect config " + cfg.string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("big.yaml: file is 1.1 MiB, over the file size cap of 1.0 MiB (--max-file-mb)"),
            std::string::npos)
      << r.output;
}

// A corpus of malformed inputs made here, one per reader the CLI reaches: each is refused with
// exit 2 and one line naming the file and the fault, and the command writes nothing.
TEST(Cli, MalformedInputsExit2WithOneLineNamingTheFileAndNoOutput) {
  const auto dir = bml::test::scratch_dir();
  const auto joints = [](double poison) {
    std::vector<double> v(2 * 24 * 3, 0.1);
    v[40] = poison;
    return bml::npy::Archive{{"joints", bml::npy::Array::from_double({2, 24, 3}, v)}};
  };
  bml::npy::save_npz(dir / "gt.npz", joints(0.2));
  bml::npy::save_npz(dir / "nan.npz", joints(std::nan("")));
  const std::string npz = bml::read_file(dir / "gt.npz");
  bml::write_file_atomic(dir / "truncated.npz", npz.substr(0, npz.size() / 2));
  bml::write_file_atomic(dir / "garbage.pt", "PK\x03\x04 not a checkpoint");
  const std::string bvh =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation "
      "Xrotation\n  End Site\n  {\n    OFFSET 0 -5 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n";
  bml::write_file_atomic(dir / "truncated.bvh", bvh + "0 0 0 0 0 0\n0 0 0\n");
  bml::write_file_atomic(dir / "nan.bvh", bvh + "0 0 0 0 0 0\n0 nan 0 0 0 0\n");
  bml::write_file_atomic(dir / "truncated.json", "{\"sensor_info\": {\"prod_line\": \"OS-1-64\", ");
  bml::write_file_atomic(dir / "nan.csv", "Laser id,Elevation,Azimuth\n1,nan,0.0\n");
  // A scene whose mesh occluder (resolved next to the config) is not a mesh.
  bml::write_file_atomic(dir / "garbage.obj", "v 0 0 0\nf 1 2 9\n");
  bml::write_file_atomic(dir / "mesh_scene.yaml",
                         "dataset: {sequences: 1, frames: 2}\nscene:\n  occluders:\n    - {kind: mesh, mesh_file: garbage.obj}\n");
  const fs::path out = dir / "out";
  const std::pair<std::string, std::string> cases[] = {
      {"evaluate --pred " + (dir / "nan.npz").string() + " --gt " + (dir / "gt.npz").string() + " --json " +
           (out / "m.json").string(),
       "nan.npz"},
      {"evaluate --pred " + (dir / "truncated.npz").string() + " --gt " + (dir / "gt.npz").string(), "truncated.npz"},
      {"infer --data " + dir.string() + " --checkpoint " + (dir / "garbage.pt").string() + " --out " + out.string(),
       "garbage.pt"},
      {"inspect motion " + (dir / "truncated.bvh").string() + " -o " + out.string(), "truncated.bvh"},
      {"inspect motion " + (dir / "nan.bvh").string() + " -o " + out.string(), "nan.bvh"},
      {"inspect sensor " + (dir / "truncated.json").string() + " -o " + (out / "s.png").string(), "truncated.json"},
      {"inspect sensor " + (dir / "nan.csv").string() + " -o " + (out / "s.png").string(), "nan.csv"},
      {"generate --config " + (dir / "mesh_scene.yaml").string() + " --out " + out.string(), "garbage.obj"},
  };
  for (const auto& [args, file] : cases) {
    const Result r = bmlicap(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("bmlicap: error: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

// A full disk (a per-file size limit: writes fail with EFBIG) stops generation with one line naming
// the file. A run that finished nothing leaves nothing; otherwise the finished sequences stay, the
// failed one is not marked done, and --resume on a free disk finishes the set with the bytes of an
// uninterrupted run.
TEST(Cli, FullDiskStopsGenerationAndResumeFinishesTheSet) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "gen.yaml",
                         "dataset: {seed: 5, sequences: 2, frames: 3, slices: 4}\n"
                         "sensor: {model: os1-32, columns: 512}\nscene: {clutter: {count: 2}}\n");
  const std::string generate = "generate --config " + cfg.string() + " --out ";
  // A limit below a frame's ~100 KB (ulimit -f counts 512-byte blocks in dash, 1024 in bash).
  const auto on_full_disk = [&](const std::string& args) {
    return bml::test::run_command("trap '' XFSZ; ulimit -f 80; exec " +
                                  (bml::test::binary_dir() / "bin" / "bmlicap").string() + " " + args);
  };
  // Exit 1 and one error line (beside the progress lines) naming the file that could not be written.
  const auto expect_disk_error = [&](const Result& r) {
    EXPECT_EQ(r.code, 1) << r.output;
    const size_t at = r.output.find("bmlicap: failed: ");
    ASSERT_NE(at, std::string::npos) << r.output;
    const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
    EXPECT_EQ(r.output.find("bmlicap: ", at + 1), std::string::npos) << r.output;
    EXPECT_NE(line.find(".pcd: write failed: "), std::string::npos) << line;
  };
  ASSERT_EQ(bmlicap(generate + (dir / "free").string()).code, 0);

  expect_disk_error(on_full_disk(generate + (dir / "fresh").string()));
  EXPECT_FALSE(fs::exists(dir / "fresh"));

  ASSERT_EQ(bmlicap(generate + (dir / "full").string() + " --shard 0/2").code, 0);
  expect_disk_error(on_full_disk(generate + (dir / "full").string() + " --resume"));
  EXPECT_TRUE(fs::exists(dir / "full" / "seq_000000" / "sequence.json"));
  EXPECT_FALSE(fs::exists(dir / "full" / "seq_000001" / "sequence.json"));
  EXPECT_FALSE(fs::exists(dir / "full" / "manifest.json"));
  for (const auto& e : fs::recursive_directory_iterator(dir / "full"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "temp file left: " << e.path();

  const Result resumed = bmlicap(generate + (dir / "full").string() + " --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(bmlicap("verify " + (dir / "full").string()).code, 0);
  EXPECT_EQ(bml::read_file(dir / "free" / "manifest.json"), bml::read_file(dir / "full" / "manifest.json"));
}

TEST(Cli, RunWritesResolvedConfigAndVerifiableManifest) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "ok.yaml", kGood);
  const fs::path out = dir / "out";
  const Result r = bmlicap("run " + cfg.string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "resolved_config.yaml"));
  EXPECT_TRUE(fs::exists(out / "representation_study.csv"));
  EXPECT_EQ(bmlicap("verify " + out.string()).code, 0);

  // The resolved config reproduces the run.
  const Result again =
      bmlicap("run " + (out / "resolved_config.yaml").string() + " --out " + (dir / "again").string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(bml::read_file(out / "representation_study.csv"),
            bml::read_file(dir / "again" / "representation_study.csv"));

  // A second run into the same directory is refused; a corrupted file is named by verify.
  EXPECT_EQ(bmlicap("run " + cfg.string() + " --out " + out.string()).code, 2);
  bml::write_file_atomic(out / "representation_study.csv", "tampered");
  const Result v = bmlicap("verify " + out.string());
  EXPECT_EQ(v.code, 1);
  EXPECT_NE(v.output.find("corrupt: representation_study.csv"), std::string::npos) << v.output;
}

TEST(Cli, InspectConfigPrintsResolvedValues) {
  const auto dir = bml::test::scratch_dir();
  const auto cfg = write(dir, "ok.yaml", kGood);
  const Result r = bmlicap("inspect config " + cfg.string() + " --set representation_study.window=16");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("window: 16"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("seed: 20261212"), std::string::npos) << r.output;
  const Result s = bmlicap("inspect config --schema");
  EXPECT_NE(s.output.find("representation_study.window"), std::string::npos) << s.output;
}

TEST(Cli, InspectSensorWritesScanAndBeamTable) {
  BML_REQUIRE_SHARED(meta, "sensors/ouster/2_0_0_os1-991913000010-64.json");
  const auto dir = bml::test::scratch_dir();
  const Result r = bmlicap("inspect sensor " + meta.string() + " --out " + (dir / "scan.png").string() +
                           " --json " + (dir / "beams.json").string() + " --slices 16");
  ASSERT_EQ(r.code, 0) << r.output;
  // A PNG, and the beam table in the file's order.
  const std::string png = bml::read_file(dir / "scan.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto j = nlohmann::json::parse(bml::read_file(dir / "beams.json"));
  ASSERT_EQ(j["beams"].size(), 64u);
  EXPECT_EQ(j["columns"].get<int>(), 1024);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 10.0, 1e-9);
  const auto file = nlohmann::json::parse(bml::read_file(meta));
  const auto& angles = file.contains("beam_intrinsics") ? file["beam_intrinsics"]["beam_altitude_angles"]
                                                        : file["beam_altitude_angles"];
  for (size_t b = 0; b < 64; ++b)
    EXPECT_NEAR(j["beams"][b]["elevation_deg"].get<double>(), angles[b].get<double>(), 1e-6) << b;
  for (const char* key : {"elevation_deg", "azimuth_offset_deg", "time_offset_s"})
    EXPECT_TRUE(j["beams"][0].contains(key)) << key;
}

TEST(Cli, InspectSensorRefusesABadFileWithExitTwo) {
  BML_REQUIRE_SHARED(bad, "sensors/ouster/malformed/complete_but_all_zeros_legacy.json");
  const auto dir = bml::test::scratch_dir();
  const Result r = bmlicap("inspect sensor " + bad.string() + " --out " + (dir / "scan.png").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("complete_but_all_zeros_legacy.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "scan.png"));
  const Result unknown = bmlicap("inspect sensor os9-64 --out " + (dir / "x.png").string());
  EXPECT_EQ(unknown.code, 2) << unknown.output;
}

TEST(Cli, BenchJsonHoldsEveryPrintedFigure) {
  const auto dir = bml::test::scratch_dir();
  const Result r = bmlicap("bench core --json " + (dir / "b.json").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string json = bml::read_file(dir / "b.json");
  for (const char* name : {"rng: philox4x32 stream uniforms", "sha256 throughput"}) {
    EXPECT_NE(r.output.find(name), std::string::npos);
    EXPECT_NE(json.find(name), std::string::npos);
  }
  EXPECT_NE(json.find("\"ratio\""), std::string::npos);
}

}  // namespace

namespace {

// The README's main job, on its embedded defaults.
TEST(Cli, SweepRefusesBadModelsWithExit2AndNoOutput) {
  const auto dir = bml::test::scratch_dir();
  const char* src = std::getenv("BML_SOURCE_DIR");
  const std::string config = (fs::path(src ? src : ".") / "configs" / "quickstart.yaml").string();
  const std::string out = " --out " + (dir / "s").string();
  const Result format = bmlicap("sweep --config " + config + out + " --model nameonly --train-data " + dir.string());
  EXPECT_EQ(format.code, 2) << format.output;
  EXPECT_NE(format.output.find("NAME=CHECKPOINT"), std::string::npos) << format.output;
  const Result missing =
      bmlicap("sweep --config " + config + out + " --model mine=" + (dir / "none.pt").string() + " --train-data " +
              dir.string());
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("none.pt"), std::string::npos) << missing.output;
  EXPECT_EQ(bmlicap("sweep --config " + config + out + " --model mine=x.pt").code, 2);
  EXPECT_FALSE(fs::exists(dir / "s"));
}

TEST(Cli, QuickstartRunsEveryStage) {
  const auto dir = bml::test::scratch_dir();
  const char* src = std::getenv("BML_SOURCE_DIR");
  const fs::path config = fs::path(src ? src : ".") / "configs" / "quickstart.yaml";
  const Result r = bmlicap("run " + config.string() + " --out " + (dir / "q").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "q" / "dataset" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "q" / "representation_study.md"));
  EXPECT_EQ(bmlicap("verify " + (dir / "q").string()).code, 0);
  EXPECT_EQ(bmlicap("verify " + (dir / "q" / "dataset").string()).code, 0);
  // The closed loop: a model, predictions for the held-out split, and their scores.
  EXPECT_TRUE(fs::exists(dir / "q" / "train" / "best.pt"));
  const auto e = nlohmann::json::parse(bml::read_file(dir / "q" / "evaluation.json"));
  EXPECT_GT(e["frames"].get<long>(), 0);
  EXPECT_GT(e["prediction"]["mpjpe_mm"].get<double>(), 0.0);
  EXPECT_GT(e["baseline_mean_pose"]["mpjpe_mm"].get<double>(), 0.0);
  // The sweep over every trained model and its report.
  EXPECT_TRUE(fs::exists(dir / "q" / "train_lidarcap" / "best.pt"));
  EXPECT_TRUE(fs::exists(dir / "q" / "pretrain" / "encoder.pt"));
  const auto sweep = nlohmann::json::parse(bml::read_file(dir / "q" / "sweep" / "results.json"));
  EXPECT_EQ(sweep["rows"].size(), 5u * 3u * 3u);
  EXPECT_TRUE(fs::exists(dir / "q" / "report" / "index.html"));
  EXPECT_TRUE(fs::exists(dir / "q" / "report" / "mpjpe_mm_vs_occlusion.png"));
  EXPECT_NE(r.output.find("report: " + (dir / "q" / "report" / "index.html").string()), std::string::npos)
      << r.output;
  // The same scores again from the command line.
  const Result again = bmlicap("evaluate --pred " + (dir / "q" / "predictions").string() + " --data " +
                               (dir / "q" / "dataset").string() + " --bootstrap 200");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("baseline (mean training pose"), std::string::npos) << again.output;
  EXPECT_EQ(
      bmlicap("evaluate --pred " + (dir / "q" / "predictions").string() + " --data " + (dir / "q").string())
          .code,
      2);
}

}  // namespace
