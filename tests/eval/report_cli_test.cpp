// `bmlicap report` as a user runs it, and its page rendered by headless Chromium: the viewer
// canvas must show the points' label colours and the ground-truth and predicted skeletons.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "bml/core/files.hpp"
#include "bml/core/image.hpp"
#include "bml/eval/report.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "report_fixture.hpp"

namespace fs = std::filesystem;
namespace rt = bml::test::report;

namespace {

struct Result {
  int code;
  std::string output;
};

Result shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1 </dev/null").c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The binary of this build tree (BML_BMLICAP comes from CMake).
Result bmlicap(const std::string& args) {
  return shell(std::string(BML_BMLICAP) + " " + args);
}

std::string last_line(const std::string& text) {
  std::string t = text;
  while (!t.empty() && t.back() == '\n') t.pop_back();
  const size_t nl = t.rfind('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

// `chromium` on PATH, or empty.
std::string find_chromium() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  size_t start = 0;
  while (start <= dirs.size()) {
    const size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / "chromium";
    if (end > start && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return "";
}

std::string file_url(const fs::path& file) {
  std::string url = "file://";
  for (unsigned char c : fs::absolute(file).lexically_normal().string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      url += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      url += hex;
    }
  }
  return url;
}

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};

bool near(bml::Rgb a, bml::Rgb b, int tolerance) {
  return std::abs(a.r - b.r) <= tolerance && std::abs(a.g - b.g) <= tolerance &&
         std::abs(a.b - b.b) <= tolerance;
}

int count_in(const bml::Canvas& c, const Box& box, bml::Rgb want) {
  int n = 0;
  for (int y = std::max(0, box.y0); y <= std::min(c.height() - 1, box.y1); ++y)
    for (int x = std::max(0, box.x0); x <= std::min(c.width() - 1, box.x1); ++x)
      if (near(c.pixel(x, y), want, 3)) ++n;
  return n;
}

}  // namespace

TEST(ReportCli, WritesReportAndPrintsPagePath) {
  const fs::path dir = bml::test::scratch_dir();
  rt::write_sweep(dir / "sweep", rt::results_json(), rt::viewer_json());
  const Result r = bmlicap("report --sweep " + (dir / "sweep").string() + " --out " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_EQ(last_line(r.output), (dir / "out" / "index.html").string()) << r.output;
  for (const char* f : {"index.html", "report.csv", "report.md", "mpjpe_mm_vs_occlusion.png"})
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / f)) << f;

  // A non-empty --out is refused without --force, and replaced with it.
  const Result again =
      bmlicap("report --sweep " + (dir / "sweep").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(again.code, 2) << again.output;
  EXPECT_NE(again.output.find("output directory is not empty (use --force"), std::string::npos)
      << again.output;
  const Result forced =
      bmlicap("report --sweep " + (dir / "sweep").string() + " --out " + (dir / "out").string() + " --force");
  EXPECT_EQ(forced.code, 0) << forced.output;
}

TEST(ReportCli, BadSweepExits2WithOneLineAndNoOutput) {
  const fs::path dir = bml::test::scratch_dir();
  rt::json results = rt::results_json();
  results["rows"][3]["metrics"]["mpjpe_mm"] = "81.2";
  rt::write_sweep(dir / "sweep", results, rt::viewer_json());
  const Result r = bmlicap("report --sweep " + (dir / "sweep").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("bmlicap: error: " + (dir / "sweep" / "results.json").string() +
                          ": rows[3].metrics.mpjpe_mm: expected a number, got a string\n"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(ReportBrowser, ViewerDrawsPointsAndSkeletonsInHeadlessChromium) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) {
    if (bml::test::running_in_ci())
      FAIL() << "chromium not found on PATH under CI (scripts/install-deps.sh installs it)";
    GTEST_SKIP() << "chromium not found on PATH; install it (apt-get install chromium) to run this test";
  }
  const fs::path dir = bml::test::scratch_dir();
  // lidarcap misses its right hand in frame 0: the rest of its skeleton is still drawn.
  rt::json viewer = rt::viewer_json();
  viewer["frames"][0]["pred"]["lidarcap"][3 * 23] = nullptr;
  rt::write_sweep(dir / "sweep", rt::results_json(), viewer);
  const bml::eval::ReportSummary s = bml::eval::write_report(dir / "sweep", dir / "out");

  // Screenshot after the page's script has run (virtual time lets it finish before the capture).
  const fs::path shot = dir / "screenshot.png";
  const auto start = std::chrono::steady_clock::now();
  const Result r = shell("HOME=" + dir.string() + " timeout 120 " + chromium +
                         " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run"
                         " --no-default-browser-check --disable-extensions --user-data-dir=" +
                         (dir / "profile").string() +
                         " --window-size=1280,2400 --virtual-time-budget=5000 --screenshot=" + shot.string() +
                         " " + file_url(s.index_html));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.code, 0) << r.output;
  ASSERT_TRUE(fs::is_regular_file(shot)) << r.output;
  std::printf("chromium screenshot took %.1f s\n", seconds);
  const bml::Canvas page = bml::Canvas::read_png(shot);

  // The viewer canvas is the only area painted in the viewer's background colour.
  const bml::Rgb background = bml::eval::viewer_background_color();
  Box box;
  for (int y = 0; y < page.height(); ++y)
    for (int x = 0; x < page.width(); ++x)
      if (near(page.pixel(x, y), background, 0)) {
        box.x0 = std::min(box.x0, x);
        box.y0 = std::min(box.y0, y);
        box.x1 = std::max(box.x1, x);
        box.y1 = std::max(box.y1, y);
      }
  ASSERT_GE(box.x1, 0) << "no viewer canvas in the screenshot";
  EXPECT_NEAR(box.width(), 960, 3);
  EXPECT_NEAR(box.height(), 600, 3);

  // Frame 0: human, ground and wall points, the ground truth and both predictions.
  for (int label : {1, 2, 3})
    EXPECT_GT(count_in(page, box, bml::label_color(label)), 40) << "label " << label;
  EXPECT_GT(count_in(page, box, bml::eval::viewer_gt_color()), 80) << "ground truth";
  EXPECT_GT(count_in(page, box, bml::eval::report_model_color(0)), 80) << "bmlicap-tiny";
  EXPECT_GT(count_in(page, box, bml::eval::report_model_color(1)), 80) << "lidarcap";
  // What frame 0 lacks: the dynamic occluder (frame 3 only) and mean-pose (not in the viewer file).
  EXPECT_LT(count_in(page, box, bml::label_color(4)), 3);
  EXPECT_LT(count_in(page, box, bml::eval::report_model_color(2)), 3);
  // The timeline under the canvas marks the dropped frame.
  const Box timeline{box.x0, box.y1 + 1, box.x1, box.y1 + 40};
  EXPECT_GT(count_in(page, timeline, bml::eval::viewer_dropped_color()), 30);
}
