// index.html: the page template filled with the summary, viewers, plots and tables; the style,
// the viewer script and every viewer's data inlined, so the page is one file beside its PNGs.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "bml/core/error.hpp"
#include "bml/eval/report.hpp"
#include "report_assets.hpp"
#include "report_model.hpp"

namespace bml::eval::report {
namespace {

using json = nlohmann::json;

json color(Rgb c) {
  return json::array({c.r, c.g, c.b});
}

// Millimetre precision keeps the page small without changing what is drawn.
json rounded(const std::vector<double>& v, double per_unit) {
  json out = json::array();
  for (double x : v) out.push_back(std::round(x * per_unit) / per_unit);
  return out;
}

json viewer_json(const Sweep& s, const Viewer& v) {
  json j;
  j["title"] = v.title;
  j["fps"] = v.fps;
  j["parents"] = v.parents;
  j["labels"] = json::array();
  for (const auto& [id, name] : v.label_names)
    j["labels"].push_back({{"id", id}, {"name", name}, {"color", color(label_color(id))}});
  j["models"] = json::array();
  for (const auto& m : v.models) {
    const size_t index =
        static_cast<size_t>(std::find(s.models.begin(), s.models.end(), m) - s.models.begin());
    j["models"].push_back({{"name", m}, {"color", color(report_model_color(index))}});
  }
  j["gt_color"] = color(viewer_gt_color());
  j["background"] = color(viewer_background_color());
  j["dropped_color"] = color(viewer_dropped_color());
  j["frames"] = json::array();
  for (const auto& f : v.frames) {
    json pred = json::object();
    for (const auto& [model, joints] : f.pred) pred[model] = rounded(joints, 1000.0);
    j["frames"].push_back({{"t", std::round(f.t * 1e6) / 1e6},
                           {"dropped", f.dropped},
                           {"points", rounded(f.points, 1000.0)},
                           {"labels", f.labels},
                           {"gt", rounded(f.gt, 1000.0)},
                           {"pred", std::move(pred)}});
  }
  return j;
}

// JSON that cannot end its <script> element: '<', '>' and '&' only occur inside strings there,
// where their \u escapes mean the same.
std::string script_json(const json& j) {
  const std::string text = j.dump();
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out += c;
  }
  return out;
}

bool contains_ci(const std::string& text, const std::string& needle) {
  const auto it = std::search(text.begin(), text.end(), needle.begin(), needle.end(), [](char a, char b) {
    return std::tolower(static_cast<unsigned char>(a)) == std::tolower(static_cast<unsigned char>(b));
  });
  return it != text.end();
}

// Replaces every {{key}} of the template in one pass; an unknown key is a build defect.
std::string fill(const std::string& tpl, const std::map<std::string, std::string>& values) {
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t open = tpl.find("{{", pos);
    if (open == std::string::npos) break;
    const size_t close = tpl.find("}}", open);
    if (close == std::string::npos) throw RuntimeError("report.html template: unclosed '{{'");
    const std::string key = tpl.substr(open + 2, close - open - 2);
    const auto it = values.find(key);
    if (it == values.end()) throw RuntimeError("report.html template: unknown field '" + key + "'");
    out.append(tpl, pos, open - pos);
    out += it->second;
    pos = close + 2;
  }
  out.append(tpl, pos, std::string::npos);
  return out;
}

std::string list(const std::vector<double>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt::format("{:g}", v[i]);
  return out;
}

}  // namespace

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string report_html(const Sweep& s, const std::vector<Table>& tables,
                        const std::vector<PlotFile>& plots) {
  const std::string script = assets::viewer_js(), style = assets::report_css();
  if (contains_ci(script, "</script"))
    throw RuntimeError("viewer.js: contains '</script', which would end the page's script");
  if (contains_ci(style, "</style"))
    throw RuntimeError("report.css: contains '</style', which would end the page's style");

  std::string models;
  for (size_t i = 0; i < s.models.size(); ++i) models += (i ? ", " : "") + s.models[i];
  const std::string summary = fmt::format(
      "Sweep <code>{}</code>: {} models ({}), occlusion levels {}, drop rates {}; {} rows of {} cells.",
      html_escape(s.dir.string()), s.models.size(), html_escape(models), list(s.levels), list(s.rates),
      s.rows.size(), s.models.size() * s.levels.size() * s.rates.size());

  std::string viewers;
  for (size_t i = 0; i < s.viewers.size(); ++i) {
    const Viewer& v = s.viewers[i];
    const std::string id = "viewer-data-" + std::to_string(i);
    viewers += "<h3>" + html_escape(v.title) + "</h3>\n";
    viewers += "<div class=\"viewer\" data-source=\"" + id + "\"></div>\n";
    viewers += "<script type=\"application/json\" id=\"" + id + "\">" + script_json(viewer_json(s, v)) +
               "</script>\n";
  }
  if (s.viewers.empty()) viewers = "<p class=\"hint\">This sweep has no viewer data.</p>\n";

  std::string figures;
  for (const auto& p : plots)
    figures += "<figure><img src=\"" + html_escape(p.file) + "\" alt=\"" + html_escape(p.caption) +
               "\"><figcaption>" + html_escape(p.caption) + "</figcaption></figure>\n";

  return fill(assets::report_html(), {{"title", "Occlusion and frame-drop sweep"},
                                      {"style", style},
                                      {"summary", summary},
                                      {"viewers", viewers},
                                      {"plots", figures},
                                      {"tables", tables_html(tables)},
                                      {"script", script}});
}

}  // namespace bml::eval::report
