// Reading and validating a sweep result directory: results.json and its viewer files.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "bml/core/error.hpp"
#include "bml/core/files.hpp"
#include "report_model.hpp"

namespace bml::eval::report {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool identifier(const std::string& k) {
  if (k.empty()) return false;
  for (char c : k)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  return true;
}

// A JSON value with the file and the JSON path it came from, so every fault is one line.
class Node {
 public:
  Node(const json& v, const std::string& file, std::string path)
      : v_(&v), file_(&file), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& fault) const {
    throw InputError(*file_ + ": " + (path_.empty() ? "" : path_ + ": ") + fault);
  }

  std::string kind() const {
    switch (v_->type()) {
      case json::value_t::null:
        return "null";
      case json::value_t::boolean:
        return "a boolean";
      case json::value_t::string:
        return "a string";
      case json::value_t::array:
        return "an array";
      case json::value_t::object:
        return "an object";
      case json::value_t::discarded:
        return "nothing";
      default:
        return "a number";
    }
  }

  void expect_object() const {
    if (!v_->is_object()) fail("expected an object, got " + kind());
  }
  bool has(const std::string& k) const { return v_->is_object() && v_->contains(k); }
  // The value under a required key.
  Node key(const std::string& k) const {
    expect_object();
    const auto it = v_->find(k);
    if (it == v_->end()) fail("missing key '" + k + "'");
    return Node(*it, *file_, child(k));
  }
  // Rejects every key not in `known`.
  void only_keys(std::initializer_list<const char*> known) const {
    expect_object();
    for (const auto& item : v_->items()) {
      bool ok = false;
      for (const char* k : known) ok = ok || item.key() == k;
      if (!ok) fail("unknown key '" + item.key() + "'");
    }
  }
  // Every key with its value, in file order.
  std::vector<std::pair<std::string, Node>> entries() const {
    expect_object();
    std::vector<std::pair<std::string, Node>> out;
    for (const auto& item : v_->items())
      out.emplace_back(item.key(), Node(item.value(), *file_, child(item.key())));
    return out;
  }

  size_t size() const {
    if (!v_->is_array()) fail("expected an array, got " + kind());
    return v_->size();
  }
  Node operator[](size_t i) const { return Node((*v_)[i], *file_, path_ + "[" + std::to_string(i) + "]"); }

  double number() const {
    if (!v_->is_number()) fail("expected a number, got " + kind());
    return v_->get<double>();
  }
  // A number, or NaN for null (how NaN and inf are written to JSON).
  double number_or_null() const { return v_->is_null() ? kNaN : number(); }
  double number_in(double lo, double hi) const {
    const double v = number();
    if (v < lo || v > hi) fail("value " + dump() + " is outside [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  int64_t integer() const {
    if (!v_->is_number_integer()) fail("expected an integer, got " + (v_->is_number() ? dump() : kind()));
    if (v_->is_number_unsigned() && v_->get<uint64_t>() > uint64_t{1} << 62) fail("integer out of range");
    return v_->get<int64_t>();
  }
  int64_t count() const {
    const int64_t v = integer();
    if (v < 0) fail("expected a non-negative integer, got " + dump());
    return v;
  }
  bool boolean() const {
    if (!v_->is_boolean()) fail("expected true or false, got " + kind());
    return v_->get<bool>();
  }
  std::string string() const {
    if (!v_->is_string()) fail("expected a string, got " + kind());
    return v_->get<std::string>();
  }
  std::string nonempty_string() const {
    std::string s = string();
    if (s.empty()) fail("expected a non-empty string");
    return s;
  }
  // An array of numbers whose length is a multiple of `group`; with allow_null, null is NaN.
  std::vector<double> numbers(size_t group, bool allow_null = false) const {
    const size_t n = size();
    std::vector<double> out;
    out.reserve(n);
    for (size_t i = 0; i < n; ++i) {
      const json& e = (*v_)[i];
      if (allow_null && e.is_null()) {
        out.push_back(kNaN);
        continue;
      }
      if (!e.is_number()) (*this)[i].fail("expected a number, got " + (*this)[i].kind());
      out.push_back(e.get<double>());
    }
    if (group > 1 && n % group != 0)
      fail("expected a multiple of " + std::to_string(group) + " numbers, got " + std::to_string(n));
    return out;
  }

  std::string dump() const { return v_->dump(); }

 private:
  static std::string fmt(double v) { return json(v).dump(); }
  std::string child(const std::string& k) const {
    if (identifier(k)) return path_.empty() ? k : path_ + "." + k;
    return path_ + "[" + json(k).dump() + "]";
  }

  const json* v_;
  const std::string* file_;
  std::string path_;
};

// Parses JSON text; a syntax error is "file:line:col: malformed JSON: ...".
json parse_json(const fs::path& file, const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const size_t at = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    Location where{file.string(), 1, 1};
    for (size_t i = 0; i < at; ++i) {
      if (text[i] == '\n') {
        ++where.line;
        where.col = 1;
      } else {
        ++where.col;
      }
    }
    // nlohmann's message after its "[json.exception...] parse error at line L, column C: " prefix.
    std::string what = e.what();
    const size_t column = what.find("column ");
    const size_t colon = column == std::string::npos ? std::string::npos : what.find(": ", column);
    if (colon != std::string::npos) what = what.substr(colon + 2);
    const std::string near = text.substr(at >= 9 ? at - 9 : 0, 20);
    if (near.find("NaN") != std::string::npos || near.find("Infinity") != std::string::npos)
      what += " (NaN and Infinity are not JSON; write null)";
    throw InputError(where, "malformed JSON: " + what);
  } catch (const json::exception& e) {
    // A number beyond double range ("1e999") is out_of_range, not a parse error.
    throw InputError(file.string() + ": malformed JSON: " + e.what());
  }
}

// A non-empty list of distinct numbers in [0, 1], returned in increasing order.
std::vector<double> levels(const Node& n) {
  std::vector<double> out;
  const size_t count = n.size();
  if (count == 0) n.fail("expected at least one value");
  for (size_t i = 0; i < count; ++i) {
    const double v = n[i].number_in(0, 1);
    for (size_t j = 0; j < i; ++j)
      if (std::fabs(out[j] - v) <= 1e-9) n[i].fail("duplicate of [" + std::to_string(j) + "]");
    out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Where a metric goes in the report: the usual ones first, in this order, then the rest as listed.
size_t metric_rank(const std::string& key) {
  static const char* const order[] = {"mpjpe_mm",        "pa_mpjpe_mm", "mpvpe_mm", "pck_",
                                      "accel_mm_frame2", "accel_m_s2",  "jitter"};
  for (size_t i = 0; i < sizeof(order) / sizeof(order[0]); ++i) {
    const std::string o = order[i];
    if (o.back() == '_' ? key.rfind(o, 0) == 0 : key == o) return i;
  }
  return sizeof(order) / sizeof(order[0]);
}

// Index of `v` in `list` (equal within 1e-9), or fail naming the list.
size_t level_index(const Node& n, const std::vector<double>& list, const char* list_name) {
  const double v = n.number();
  for (size_t i = 0; i < list.size(); ++i)
    if (std::fabs(list[i] - v) <= 1e-9) return i;
  n.fail(n.dump() + " is not one of " + list_name);
}

// Index of a model name in `models`, or fail naming where the list came from.
size_t model_index(const Node& n, const std::vector<std::string>& models, const char* list_name) {
  const std::string name = n.string();
  for (size_t i = 0; i < models.size(); ++i)
    if (models[i] == name) return i;
  n.fail("unknown model '" + name + "' (not in " + list_name + ")");
}

// A relative path that stays inside the sweep directory.
std::string relative_file(const Node& n) {
  const std::string rel = n.nonempty_string();
  const fs::path p(rel);
  if (p.is_absolute()) n.fail("'" + rel + "' must be relative to the sweep directory");
  for (const auto& part : p)
    if (part == "..") n.fail("'" + rel + "' leaves the sweep directory");
  return rel;
}

std::vector<std::string> model_list(const Node& n) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < n.size(); ++i) {
    out.push_back(n[i].nonempty_string());
    if (!seen.insert(out.back()).second) n[i].fail("duplicate model '" + out.back() + "'");
  }
  return out;
}

ViewerFrame read_frame(const Node& f, const Viewer& v) {
  f.only_keys({"t", "dropped", "points", "labels", "gt", "pred"});
  ViewerFrame frame;
  frame.t = f.key("t").number();
  frame.dropped = f.key("dropped").boolean();
  frame.points = f.key("points").numbers(3);
  const Node labels = f.key("labels");
  const size_t points = frame.points.size() / 3;
  if (labels.size() != points)
    labels.fail("expected " + std::to_string(points) + " labels (one per point), got " +
                std::to_string(labels.size()));
  for (size_t i = 0; i < points; ++i) {
    const int64_t label = labels[i].integer();
    if (label < 0 || label > (1 << 30) || v.label_names.count(static_cast<int>(label)) == 0)
      labels[i].fail("label " + std::to_string(label) + " is not in label_names");
    frame.labels.push_back(static_cast<int>(label));
  }
  const size_t joints = v.parents.size() * 3;
  const Node gt = f.key("gt");
  frame.gt = gt.numbers(3);
  if (frame.gt.size() != joints)
    gt.fail("expected " + std::to_string(joints) + " numbers (" + std::to_string(v.parents.size()) +
            " joints), got " + std::to_string(frame.gt.size()));
  if (f.has("pred")) {
    for (const auto& [model, p] : f.key("pred").entries()) {
      bool known = false;
      for (const auto& m : v.models) known = known || m == model;
      if (!known) p.fail("unknown model '" + model + "' (not in this file's models)");
      // A prediction may miss joints (null, as NaN is written); ground truth and points may not.
      std::vector<double> joints_xyz = p.numbers(3, true);
      if (joints_xyz.size() != joints)
        p.fail("expected " + std::to_string(joints) + " numbers, got " + std::to_string(joints_xyz.size()));
      frame.pred.emplace(model, std::move(joints_xyz));
    }
  }
  return frame;
}

Viewer read_viewer(const fs::path& file, const Sweep& sweep) {
  const std::string name = file.string();
  const json doc = parse_json(file, read_file(file));
  const Node root(doc, name, "");
  root.only_keys({"fps", "parents", "label_names", "models", "frames"});
  Viewer v;
  const Node fps = root.key("fps");
  v.fps = fps.number();
  if (!(v.fps > 0) || v.fps > 10000) fps.fail("expected a frame rate in (0, 10000], got " + fps.dump());

  const Node parents = root.key("parents");
  if (parents.size() == 0) parents.fail("expected at least one joint");
  for (size_t i = 0; i < parents.size(); ++i) {
    const int64_t p = parents[i].integer();
    if (i == 0 && p != -1) parents[i].fail("the root joint's parent must be -1");
    if (i > 0 && (p < 0 || p >= static_cast<int64_t>(i)))
      parents[i].fail("parent " + std::to_string(p) + " must be a joint before this one");
    v.parents.push_back(static_cast<int>(p));
  }

  for (const auto& [key, value] : root.key("label_names").entries()) {
    size_t used = 0;
    int label = -1;
    try {
      label = std::stoi(key, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != key.size() || label < 0) value.fail("label keys must be non-negative integers");
    v.label_names[label] = value.string();
  }

  const Node models = root.key("models");
  v.models = model_list(models);
  for (size_t i = 0; i < v.models.size(); ++i) model_index(models[i], sweep.models, "results.json models");

  const Node frames = root.key("frames");
  if (frames.size() == 0) frames.fail("expected at least one frame");
  for (size_t i = 0; i < frames.size(); ++i) v.frames.push_back(read_frame(frames[i], v));
  return v;
}

}  // namespace

const SweepRow* Sweep::find(size_t model, size_t level, size_t rate) const {
  for (const auto& r : rows)
    if (r.model_index == model && r.level_index == level && r.rate_index == rate) return &r;
  return nullptr;
}

Sweep read_sweep(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": sweep directory not found");
  const fs::path file = dir / "results.json";
  const std::string name = file.string();
  const json doc = parse_json(file, read_file(file));
  const Node root(doc, name, "");
  root.only_keys({"format", "models", "occlusion_levels", "drop_rates", "metrics", "rows", "viewer"});

  Sweep s;
  s.dir = dir;
  const Node format = root.key("format");
  if (format.integer() != 1) format.fail("unsupported format " + format.dump() + " (this report reads 1)");
  const Node models = root.key("models");
  s.models = model_list(models);
  if (s.models.empty()) models.fail("expected at least one model");
  s.levels = levels(root.key("occlusion_levels"));
  s.rates = levels(root.key("drop_rates"));

  // Metric keys become file names, so they are restricted to a portable alphabet.
  const Node metrics = root.key("metrics");
  for (const auto& [key, label] : metrics.entries()) {
    for (char c : key)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '.' && c != '-')
        label.fail("metric keys may hold only letters, digits, '_', '.' and '-'");
    if (key.empty() || key[0] == '.') label.fail("metric keys may not be empty or start with '.'");
    s.metrics.push_back({key, label.nonempty_string()});
  }
  if (s.metrics.empty()) metrics.fail("expected at least one metric");
  std::stable_sort(s.metrics.begin(), s.metrics.end(),
                   [](const Metric& a, const Metric& b) { return metric_rank(a.key) < metric_rank(b.key); });

  const Node rows = root.key("rows");
  if (rows.size() == 0) rows.fail("expected at least one row");
  for (size_t i = 0; i < rows.size(); ++i) {
    const Node r = rows[i];
    r.only_keys({"model", "occlusion_target", "occlusion_measured", "drop_rate", "drop_measured", "sequences",
                 "frames", "metrics", "scenario"});
    SweepRow row;
    row.model_index = model_index(r.key("model"), s.models, "models");
    row.model = s.models[row.model_index];
    row.level_index = level_index(r.key("occlusion_target"), s.levels, "occlusion_levels");
    row.occlusion_target = s.levels[row.level_index];
    const Node measured = r.key("occlusion_measured");
    row.occlusion_measured = measured.number_or_null();
    if (row.occlusion_measured < 0 || row.occlusion_measured > 1)
      measured.fail("value " + measured.dump() + " is outside [0, 1]");
    row.rate_index = level_index(r.key("drop_rate"), s.rates, "drop_rates");
    row.drop_rate = s.rates[row.rate_index];
    row.drop_measured = kNaN;
    if (r.has("drop_measured")) {
      const Node drop = r.key("drop_measured");
      row.drop_measured = drop.number_or_null();
      if (row.drop_measured < 0 || row.drop_measured > 1)
        drop.fail("value " + drop.dump() + " is outside [0, 1]");
      s.has_drop_measured = true;
    }
    row.sequences = r.key("sequences").count();
    row.frames = r.key("frames").count();
    const Node m = r.key("metrics");
    for (const auto& metric : s.metrics) row.metrics.push_back(m.key(metric.key).number_or_null());
    for (const auto& [key, value] : m.entries()) {
      bool known = false;
      for (const auto& metric : s.metrics) known = known || metric.key == key;
      if (!known) m.fail("unknown metric '" + key + "' (not in metrics)");
    }
    for (size_t j = 0; j < s.rows.size(); ++j) {
      const SweepRow& o = s.rows[j];
      if (o.model_index == row.model_index && o.level_index == row.level_index &&
          o.rate_index == row.rate_index)
        r.fail("same model, occlusion_target and drop_rate as rows[" + std::to_string(j) + "]");
    }
    s.rows.push_back(std::move(row));
  }

  if (root.has("viewer")) {
    const Node viewers = root.key("viewer");
    for (size_t i = 0; i < viewers.size(); ++i) {
      const Node e = viewers[i];
      e.only_keys({"title", "file"});
      const std::string title = e.key("title").string();
      const Node file_node = e.key("file");
      const std::string rel = relative_file(file_node);
      if (!fs::is_regular_file(dir / rel, ec)) file_node.fail("file not found: " + (dir / rel).string());
      Viewer v = read_viewer(dir / rel, s);
      v.title = title;
      v.file = rel;
      s.viewers.push_back(std::move(v));
    }
  }
  return s;
}

}  // namespace bml::eval::report
