// The sweep report from a synthetic sweep directory: CSV, markdown, plots and the page, and
// strict one-line errors that leave nothing behind.
#include "bml/eval/report.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "bml/core/image.hpp"
#include "bml/testsupport/shared_data.hpp"
#include "report_fixture.hpp"

namespace fs = std::filesystem;
namespace rt = bml::test::report;
using rt::json;

namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  return out;
}

size_t count(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

int pixels_of(const bml::Canvas& c, bml::Rgb want) {
  int n = 0;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x) {
      const bml::Rgb p = c.pixel(x, y);
      if (p.r == want.r && p.g == want.g && p.b == want.b) ++n;
    }
  return n;
}

// The text of the first <script type="application/json"> element, up to the first "</script".
std::string embedded_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"viewer-data-0\">";
  const size_t begin = html.find(open);
  if (begin == std::string::npos) return "";
  const size_t start = begin + open.size();
  return html.substr(start, html.find("</script", start) - start);
}

// Writes `results` and `viewer` as the sweep and expects write_report to refuse it with a
// one-line InputError holding every part, and no output directory.
void expect_rejected(const json& results, const json& viewer, const std::vector<std::string>& parts) {
  const fs::path dir = bml::test::scratch_dir();
  rt::write_sweep(dir / "sweep", results, viewer);
  const fs::path out = dir / "out";
  try {
    bml::eval::write_report(dir / "sweep", out);
    ADD_FAILURE() << "accepted";
  } catch (const bml::InputError& e) {
    const std::string what = e.what();
    for (const auto& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

TEST(Report, WritesCsvMarkdownPlotsAndPage) {
  const fs::path dir = bml::test::scratch_dir();
  rt::write_sweep(dir / "sweep", rt::results_json(), rt::viewer_json());
  const fs::path out = dir / "out";
  const bml::eval::ReportSummary s = bml::eval::write_report(dir / "sweep", out);
  EXPECT_EQ(s.rows, 17u);
  EXPECT_EQ(s.models, rt::kModels);
  EXPECT_EQ(s.viewers, 1u);
  EXPECT_EQ(s.index_html, out / "index.html");

  // CSV: a header and one line per row, every metric, null as nan.
  const auto csv = lines(bml::read_file(s.csv));
  ASSERT_EQ(csv.size(), 18u);
  EXPECT_EQ(
      csv[0],
      "model,occlusion_target,occlusion_measured,drop_rate,sequences,frames,mpjpe_mm,pa_mpjpe_mm,pck_0.5,"
      "accel_mm_frame2,accel_m_s2,jitter");
  size_t line = 1;
  for (size_t m = 0; m < 3; ++m)
    for (size_t r = 0; r < 2; ++r)
      for (size_t l = 0; l < 3; ++l) {
        if (rt::missing_cell(m, l, r)) continue;
        const auto f = fields(csv[line++]);
        ASSERT_EQ(f.size(), 12u) << csv[line - 1];
        EXPECT_EQ(f[0], rt::kModels[m]);
        EXPECT_DOUBLE_EQ(std::stod(f[1]), rt::kLevels[l]);
        EXPECT_DOUBLE_EQ(std::stod(f[2]), std::min(1.0, rt::kLevels[l] + 0.013));
        EXPECT_DOUBLE_EQ(std::stod(f[3]), rt::kRates[r]);
        EXPECT_EQ(f[4], "2");
        EXPECT_EQ(f[5], "60");
        EXPECT_DOUBLE_EQ(std::stod(f[6]), rt::mpjpe(m, l, r));
        EXPECT_DOUBLE_EQ(std::stod(f[9]), rt::accel(m, l, r));
        if (rt::null_jitter(m, l, r))
          EXPECT_EQ(f[11], "nan");
        else
          EXPECT_DOUBLE_EQ(std::stod(f[11]), 20.5 + static_cast<double>(m));
      }

  // Markdown: one table per metric plus measured occlusion; models are rows, cells columns.
  const std::string md = bml::read_file(s.markdown);
  EXPECT_EQ(count(md, "\n## "), 7u);
  EXPECT_NE(md.find("## MPJPE (mm)\n\n| model | occ 0 / drop 0 | occ 0.4 / drop 0 | occ 0.8 / drop 0 | "
                    "occ 0 / drop 0.5 | occ 0.4 / drop 0.5 | occ 0.8 / drop 0.5 |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| bmlicap-tiny | 50.5 | 90.5 | 130.5 | 60.5 | 100.5 | 140.5 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| mean-pose | 70.5 | 110.5 | 150.5 | 80.5 | 120.5 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| bmlicap-tiny | 20.5 | 20.5 | 20.5 | 20.5 | n/a | 20.5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| lidarcap | 0.930 | 0.730 | 0.530 | 0.930 | 0.730 | 0.530 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## measured occlusion"), std::string::npos);
  EXPECT_NE(md.find("| lidarcap | 0.013 | 0.413 | 0.813 | 0.013 | 0.413 | 0.813 |"), std::string::npos) << md;

  // Plots: every metric against occlusion (a panel per drop rate) and drop rate (per level).
  ASSERT_EQ(s.plots.size(), 12u);
  for (const char* name : {"mpjpe_mm_vs_occlusion.png", "mpjpe_mm_vs_drop_rate.png",
                           "accel_mm_frame2_vs_occlusion.png", "accel_mm_frame2_vs_drop_rate.png"})
    EXPECT_NE(std::find(s.plots.begin(), s.plots.end(), out / name), s.plots.end()) << name;
  for (const auto& p : s.plots) {
    const std::string bytes = bml::read_file(p);
    ASSERT_GT(bytes.size(), 5000u) << p;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << p;
  }
  // Two panels in a row, and three levels as a 2 x 2 grid.
  const bml::Canvas by_level = bml::Canvas::read_png(out / "mpjpe_mm_vs_occlusion.png");
  EXPECT_EQ(by_level.width(), 2 * 620);
  EXPECT_EQ(by_level.height(), 400);
  const bml::Canvas by_rate = bml::Canvas::read_png(out / "mpjpe_mm_vs_drop_rate.png");
  EXPECT_EQ(by_rate.width(), 2 * 620);
  EXPECT_EQ(by_rate.height(), 2 * 400);
  for (size_t m = 0; m < 3; ++m) EXPECT_GT(pixels_of(by_level, bml::eval::report_model_color(m)), 100) << m;

  // The page: tables, plots, inlined viewer script, and data that cannot close its element.
  const std::string html = bml::read_file(s.index_html);
  EXPECT_NE(html.find("<td class=\"num\">90.5</td>"), std::string::npos);
  for (const auto& p : s.plots)
    EXPECT_NE(html.find("<img src=\"" + p.filename().string() + "\""), std::string::npos) << p;
  EXPECT_NE(html.find("function Viewer(root, data)"), std::string::npos);
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("{{"), std::string::npos);
  EXPECT_NE(html.find("<h3>occlusion 0.4, drop 0.5, seq_0000 &lt;/script&gt;&lt;b&gt;</h3>"),
            std::string::npos);
  // Exactly the data element and the viewer script end with </script>.
  EXPECT_EQ(count(html, "</script"), 2u);
  const std::string data_text = embedded_data(html);
  ASSERT_FALSE(data_text.empty());
  EXPECT_EQ(data_text.find('<'), std::string::npos);
  const json data = json::parse(data_text);
  EXPECT_EQ(data["title"], rt::kViewerTitle);
  ASSERT_EQ(data["frames"].size(), 5u);
  const json viewer = rt::viewer_json();
  const json& f0 = data["frames"][0];
  EXPECT_EQ(f0["points"].size(), viewer["frames"][0]["points"].size());
  for (size_t i = 0; i < f0["points"].size(); ++i)
    EXPECT_NEAR(f0["points"][i].get<double>(), viewer["frames"][0]["points"][i].get<double>(), 6e-4);
  for (size_t i = 0; i < 72; ++i)
    EXPECT_NEAR(f0["gt"][i].get<double>(), viewer["frames"][0]["gt"][i].get<double>(), 6e-4);
  EXPECT_TRUE(data["frames"][2]["dropped"].get<bool>());
  EXPECT_TRUE(data["frames"][2]["pred"].empty());
  EXPECT_EQ(data["frames"][1]["pred"].size(), 1u);
  bool hostile_label = false;
  for (const auto& l : data["labels"]) hostile_label = hostile_label || l["name"] == rt::kHostileLabel;
  EXPECT_TRUE(hostile_label);
  const bml::Rgb gold = bml::eval::report_model_color(0);
  EXPECT_EQ(data["models"][0]["color"], json::array({gold.r, gold.g, gold.b}));

  // Only the report's files, none left as temporaries, the page written last.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string()[0], '.') << e.path();
    EXPECT_LE(fs::last_write_time(e.path()), fs::last_write_time(s.index_html)) << e.path();
  }
}

TEST(Report, ReadsMeasuredDropRateUnsortedListsAndPartialPredictions) {
  // As the sweep writes it: metrics keyed alphabetically, drop_measured per row, a joint the
  // model did not predict (null), and levels listed in any order.
  const fs::path dir = bml::test::scratch_dir();
  json results = rt::results_json();
  results["metrics"] = nlohmann::json::parse(results["metrics"].dump());
  ASSERT_EQ(results["metrics"].begin().key(), "accel_m_s2");
  results["occlusion_levels"] = {0.8, 0.0, 0.4};
  for (auto& row : results["rows"]) row["drop_measured"] = row["drop_rate"].get<double>() * 0.9;
  results["rows"][2]["drop_measured"] = nullptr;
  json viewer = rt::viewer_json();
  viewer["frames"][0]["pred"]["lidarcap"][4] = nullptr;
  rt::write_sweep(dir / "sweep", results, viewer);
  const bml::eval::ReportSummary s = bml::eval::write_report(dir / "sweep", dir / "out");

  const auto csv = lines(bml::read_file(s.csv));
  ASSERT_EQ(csv.size(), 18u);
  EXPECT_EQ(csv[0],
            "model,occlusion_target,occlusion_measured,drop_rate,drop_measured,sequences,frames,mpjpe_mm,"
            "pa_mpjpe_mm,pck_0.5,accel_mm_frame2,accel_m_s2,jitter");
  EXPECT_EQ(fields(csv[3])[4], "nan");
  EXPECT_DOUBLE_EQ(std::stod(fields(csv[4])[4]), 0.45);
  // The usual metrics first, MPJPE leading; the sorted levels as columns.
  const std::string md = bml::read_file(s.markdown);
  EXPECT_LT(md.find("## MPJPE (mm)"), md.find("## PA-MPJPE (mm)"));
  EXPECT_LT(md.find("## PA-MPJPE (mm)"), md.find("## PCK@0.5"));
  EXPECT_LT(md.find("## PCK@0.5"), md.find("## accel error (mm/frame^2)"));
  EXPECT_LT(md.find("## jitter"), md.find("## measured occlusion"));
  EXPECT_NE(md.find("| bmlicap-tiny | 50.5 | 90.5 | 130.5 | 60.5 | 100.5 | 140.5 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("## measured drop rate"), std::string::npos);
  EXPECT_NE(md.find("| bmlicap-tiny | 0.000 | 0.000 | n/a | 0.450 | 0.450 | 0.450 |"), std::string::npos)
      << md;
  // The missing joint reaches the page as null.
  const json data = json::parse(embedded_data(bml::read_file(s.index_html)));
  EXPECT_TRUE(data["frames"][0]["pred"]["lidarcap"][4].is_null());
  EXPECT_TRUE(data["frames"][0]["pred"]["lidarcap"][5].is_number());
}

TEST(Report, ModelColoursDifferFromLabelAndSkeletonColours) {
  auto same = [](bml::Rgb a, bml::Rgb b) {
    return std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) < 40;
  };
  for (size_t m = 0; m < 8; ++m) {
    const bml::Rgb c = bml::eval::report_model_color(m);
    for (int label = 0; label < 12; ++label)
      EXPECT_FALSE(same(c, bml::label_color(label))) << m << " " << label;
    EXPECT_FALSE(same(c, bml::eval::viewer_gt_color())) << m;
    EXPECT_FALSE(same(c, bml::eval::viewer_background_color())) << m;
    for (size_t o = 0; o < m; ++o) EXPECT_FALSE(same(c, bml::eval::report_model_color(o))) << m << " " << o;
  }
}

TEST(Report, RejectsMissingKey) {
  json results = rt::results_json();
  results.erase("drop_rates");
  expect_rejected(results, rt::viewer_json(), {"results.json: missing key 'drop_rates'"});
  results = rt::results_json();
  results["rows"][4]["metrics"].erase("pck_0.5");
  expect_rejected(results, rt::viewer_json(), {"results.json: rows[4].metrics: missing key 'pck_0.5'"});
  json viewer = rt::viewer_json();
  viewer["frames"][3].erase("gt");
  expect_rejected(rt::results_json(), viewer,
                  {"occ0.40_drop0.50_seq_0000.json: frames[3]: missing key 'gt'"});
}

TEST(Report, RejectsWrongType) {
  json results = rt::results_json();
  results["rows"][3]["metrics"]["mpjpe_mm"] = "81.2";
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[3].metrics.mpjpe_mm: expected a number, got a string"});
  results = rt::results_json();
  results["rows"][0]["frames"] = 60.5;
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[0].frames: expected an integer, got 60.5"});
  results = rt::results_json();
  results["metrics"]["pck_0.5"] = 3;
  expect_rejected(results, rt::viewer_json(), {"results.json: metrics[\"pck_0.5\"]: expected a string"});
  json viewer = rt::viewer_json();
  viewer["frames"][0]["dropped"] = 0;
  expect_rejected(rt::results_json(), viewer, {".json: frames[0].dropped: expected true or false"});
}

TEST(Report, RejectsUnknownModelLevelOrKey) {
  json results = rt::results_json();
  results["rows"][0]["model"] = "nobody";
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[0].model: unknown model 'nobody' (not in models)"});
  results = rt::results_json();
  results["rows"][2]["occlusion_target"] = 0.3;
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[2].occlusion_target: 0.3 is not one of occlusion_levels"});
  results = rt::results_json();
  results["rows"][1]["metrics"]["mpjpe"] = 1.0;
  expect_rejected(results, rt::viewer_json(), {"results.json: rows[1].metrics: unknown metric 'mpjpe'"});
  results = rt::results_json();
  results["rows"][1]["modle"] = "x";
  expect_rejected(results, rt::viewer_json(), {"results.json: rows[1]: unknown key 'modle'"});
  results = rt::results_json();
  results["rows"].push_back(results["rows"][5]);
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[17]: same model, occlusion_target and drop_rate as rows[5]"});
  json viewer = rt::viewer_json();
  viewer["frames"][0]["pred"]["nobody"] = viewer["frames"][0]["gt"];
  expect_rejected(rt::results_json(), viewer, {".json: frames[0].pred.nobody: unknown model 'nobody'"});
  viewer = rt::viewer_json();
  viewer["models"].push_back("other");
  expect_rejected(rt::results_json(), viewer,
                  {".json: models[2]: unknown model 'other' (not in results.json models)"});
}

TEST(Report, RejectsMissingOrEscapingViewerFile) {
  const fs::path dir = bml::test::scratch_dir();
  rt::write_sweep(dir / "sweep", rt::results_json(), rt::viewer_json());
  fs::remove(dir / "sweep" / rt::kViewerFile);
  try {
    bml::eval::write_report(dir / "sweep", dir / "out");
    ADD_FAILURE() << "accepted";
  } catch (const bml::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("results.json: viewer[0].file: file not found: "), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(rt::kViewerFile), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  json results = rt::results_json();
  results["viewer"][0]["file"] = "../elsewhere.json";
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: viewer[0].file: '../elsewhere.json' leaves the sweep"});
}

TEST(Report, RejectsNaNWhereANumberIsRequired) {
  // NaN as Python writes it is not JSON: the error names the file, line and column.
  const fs::path dir = bml::test::scratch_dir();
  rt::write_sweep(dir / "sweep", rt::results_json(), rt::viewer_json());
  std::string text = bml::read_file(dir / "sweep" / "results.json");
  const std::string first = "\"mpjpe_mm\": 50.5";
  ASSERT_NE(text.find(first), std::string::npos);
  text.replace(text.find(first), first.size(), "\"mpjpe_mm\": NaN");
  rt::write_text(dir / "sweep" / "results.json", text);
  try {
    bml::eval::write_report(dir / "sweep", dir / "out");
    ADD_FAILURE() << "accepted";
  } catch (const bml::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("results.json:"), std::string::npos) << what;
    EXPECT_NE(what.find(": malformed JSON: "), std::string::npos) << what;
    EXPECT_NE(what.find("(NaN and Infinity are not JSON; write null)"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  // A number beyond double range is nlohmann's out_of_range, not a parse error.
  text.replace(text.find("NaN"), 3, "1e999");
  rt::write_text(dir / "sweep" / "results.json", text);
  EXPECT_THROW(bml::eval::write_report(dir / "sweep", dir / "out"), bml::InputError);
  EXPECT_FALSE(fs::exists(dir / "out"));

  // null (how NaN is written) is n/a in a metric, but not where the layout needs a number.
  json results = rt::results_json();
  results["rows"][1]["occlusion_target"] = nullptr;
  expect_rejected(results, rt::viewer_json(),
                  {"results.json: rows[1].occlusion_target: expected a number, got null"});
  json viewer = rt::viewer_json();
  viewer["frames"][1]["gt"][5] = nullptr;
  expect_rejected(rt::results_json(), viewer,
                  {"occ0.40_drop0.50_seq_0000.json: frames[1].gt[5]: expected a number, got null"});
  viewer = rt::viewer_json();
  viewer["frames"][0]["points"][7] = nullptr;
  expect_rejected(rt::results_json(), viewer, {".json: frames[0].points[7]: expected a number, got null"});
}

TEST(Report, RejectsInconsistentViewerFrames) {
  json viewer = rt::viewer_json();
  viewer["frames"][0]["labels"].erase(viewer["frames"][0]["labels"].size() - 1);
  expect_rejected(rt::results_json(), viewer, {".json: frames[0].labels: expected "});
  viewer = rt::viewer_json();
  viewer["frames"][0]["labels"][0] = 9;
  expect_rejected(rt::results_json(), viewer, {".json: frames[0].labels[0]: label 9 is not in label_names"});
  viewer = rt::viewer_json();
  viewer["frames"][3]["pred"]["bmlicap-tiny"].erase(0);
  expect_rejected(rt::results_json(), viewer,
                  {".json: frames[3].pred[\"bmlicap-tiny\"]: expected a multiple of 3"});
  viewer = rt::viewer_json();
  viewer["parents"][4] = 7;
  expect_rejected(rt::results_json(), viewer,
                  {".json: parents[4]: parent 7 must be a joint before this one"});
  viewer = rt::viewer_json();
  viewer["fps"] = 0;
  expect_rejected(rt::results_json(), viewer, {".json: fps: expected a frame rate"});
}

TEST(Report, RejectsMissingSweepAndBadFormat) {
  const fs::path dir = bml::test::scratch_dir();
  EXPECT_THROW(bml::eval::write_report(dir / "absent", dir / "out"), bml::InputError);
  EXPECT_FALSE(fs::exists(dir / "out"));
  json results = rt::results_json();
  results["format"] = 2;
  expect_rejected(results, rt::viewer_json(), {"results.json: format: unsupported format 2"});
  results = rt::results_json();
  results["occlusion_levels"] = {0.0, 0.4, 0.4};
  expect_rejected(results, rt::viewer_json(), {"results.json: occlusion_levels[2]: duplicate of [1]"});
  results = rt::results_json();
  results["metrics"]["../x"] = "escape";
  expect_rejected(results, rt::viewer_json(), {"results.json: metrics[\"../x\"]: metric keys may hold only"});
}
