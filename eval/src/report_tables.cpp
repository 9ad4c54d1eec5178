// The sweep as tables (markdown and HTML) and as long-format CSV.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report_model.hpp"

namespace bml::eval::report {
namespace {

std::string number(double v, int decimals) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "n/a";
}

// Decimals for a column of values: fewer for large magnitudes.
int decimals_for(const std::vector<double>& values) {
  double top = 0;
  for (double v : values)
    if (std::isfinite(v)) top = std::max(top, std::fabs(v));
  return top >= 10 ? 1 : top >= 1 ? 2 : 3;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : "nan";
}

std::string markdown_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string list(const std::vector<double>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt::format("{:g}", v[i]);
  return out;
}

std::string list(const std::vector<std::string>& v) {
  std::string out;
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + v[i];
  return out;
}

// One table: rows are models, columns the (level, rate) cells, drop rate outermost.
Table cell_table(const Sweep& s, const std::string& title, double (*value)(const SweepRow&, size_t),
                 size_t metric) {
  Table t;
  t.title = title;
  t.header.push_back("model");
  for (double rate : s.rates)
    for (double level : s.levels) t.header.push_back(fmt::format("occ {:g} / drop {:g}", level, rate));
  std::vector<double> all;
  for (const auto& r : s.rows) all.push_back(value(r, metric));
  const int decimals = decimals_for(all);
  for (size_t m = 0; m < s.models.size(); ++m) {
    std::vector<std::string> row{s.models[m]};
    for (size_t k = 0; k < s.rates.size(); ++k)
      for (size_t l = 0; l < s.levels.size(); ++l) {
        const SweepRow* r = s.find(m, l, k);
        row.push_back(r ? number(value(*r, metric), decimals) : "-");
      }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace

std::vector<Table> sweep_tables(const Sweep& s) {
  std::vector<Table> tables;
  for (size_t i = 0; i < s.metrics.size(); ++i)
    tables.push_back(cell_table(
        s, s.metrics[i].label, [](const SweepRow& r, size_t k) { return r.metrics[k]; }, i));
  tables.push_back(cell_table(
      s, "measured occlusion", [](const SweepRow& r, size_t) { return r.occlusion_measured; }, 0));
  if (s.has_drop_measured)
    tables.push_back(cell_table(
        s, "measured drop rate", [](const SweepRow& r, size_t) { return r.drop_measured; }, 0));
  return tables;
}

std::string tables_markdown(const Sweep& s, const std::vector<Table>& tables) {
  std::string md = "# Occlusion and frame-drop sweep\n\n";
  md += fmt::format("Sweep: `{}`. Models: {}. Occlusion levels (target): {}. Drop rates: {}. ",
                    s.dir.string(), markdown_cell(list(s.models)), list(s.levels), list(s.rates));
  md += fmt::format("{} rows of {} cells.\n\n", s.rows.size(),
                    s.models.size() * s.levels.size() * s.rates.size());
  md +=
      "Columns are occlusion level (target) / frame-drop rate; `-` = no row in the sweep, `n/a` = not a "
      "number.\n";
  for (const auto& t : tables) {
    md += "\n## " + markdown_cell(t.title) + "\n\n|";
    for (const auto& h : t.header) md += " " + markdown_cell(h) + " |";
    md += "\n|";
    for (size_t i = 0; i < t.header.size(); ++i) md += i == 0 ? "---|" : "---:|";
    md += "\n";
    for (const auto& row : t.rows) {
      md += "|";
      for (const auto& c : row) md += " " + markdown_cell(c) + " |";
      md += "\n";
    }
  }
  return md;
}

std::string tables_html(const std::vector<Table>& tables) {
  std::string html;
  for (const auto& t : tables) {
    html += "<h3>" + html_escape(t.title) + "</h3>\n<div class=\"table-wrap\"><table>\n<thead><tr>";
    for (size_t i = 0; i < t.header.size(); ++i)
      html += std::string(i == 0 ? "<th>" : "<th class=\"num\">") + html_escape(t.header[i]) + "</th>";
    html += "</tr></thead>\n<tbody>\n";
    for (const auto& row : t.rows) {
      html += "<tr>";
      for (size_t i = 0; i < row.size(); ++i) {
        const bool missing = row[i] == "-" || row[i] == "n/a";
        html += i == 0 ? "<th>" : missing ? "<td class=\"num na\">" : "<td class=\"num\">";
        html += html_escape(row[i]) + (i == 0 ? "</th>" : "</td>");
      }
      html += "</tr>\n";
    }
    html += "</tbody></table></div>\n";
  }
  return html;
}

std::string sweep_csv(const Sweep& s) {
  std::string csv = "model,occlusion_target,occlusion_measured,drop_rate";
  if (s.has_drop_measured) csv += ",drop_measured";
  csv += ",sequences,frames";
  for (const auto& m : s.metrics) csv += "," + csv_field(m.key);
  csv += "\n";
  for (const auto& r : s.rows) {
    csv += fmt::format("{},{},{},{}", csv_field(r.model), csv_number(r.occlusion_target),
                       csv_number(r.occlusion_measured), csv_number(r.drop_rate));
    if (s.has_drop_measured) csv += "," + csv_number(r.drop_measured);
    csv += fmt::format(",{},{}", r.sequences, r.frames);
    for (double v : r.metrics) csv += "," + csv_number(v);
    csv += "\n";
  }
  return csv;
}

}  // namespace bml::eval::report
