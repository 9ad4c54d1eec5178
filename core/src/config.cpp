#include "bml/core/config.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "bml/core/limits.hpp"

namespace bml::cfg {
namespace fs = std::filesystem;

const Node* Node::find(std::string_view key) const {
  for (const auto& [k, v] : map)
    if (k == key) return &v;
  return nullptr;
}

Node* Node::find(std::string_view key) {
  for (auto& [k, v] : map)
    if (k == key) return &v;
  return nullptr;
}

Node& Node::set(const std::string& key, Node value) {
  if (kind == Kind::Null) kind = Kind::Map;
  if (Node* existing = find(key)) {
    *existing = std::move(value);
    return *existing;
  }
  map.emplace_back(key, std::move(value));
  return map.back().second;
}

Node Node::make_scalar(std::string value, Location loc) {
  Node n;
  n.kind = Kind::Scalar;
  n.scalar = std::move(value);
  n.loc = std::move(loc);
  return n;
}

namespace {

Location mark_location(const std::string& file, const YAML::Mark& m) {
  return Location{file, m.line + 1, m.column + 1};
}

Node convert(const YAML::Node& y, const std::string& file) {
  Node n;
  n.loc = mark_location(file, y.Mark());
  switch (y.Type()) {
    case YAML::NodeType::Scalar:
      n.kind = Node::Kind::Scalar;
      n.scalar = y.Scalar();
      n.quoted = y.Tag() == "!";
      break;
    case YAML::NodeType::Sequence:
      n.kind = Node::Kind::Seq;
      for (const auto& item : y) n.seq.push_back(convert(item, file));
      break;
    case YAML::NodeType::Map:
      n.kind = Node::Kind::Map;
      for (const auto& kv : y) {
        if (!kv.first.IsScalar())
          throw InputError(mark_location(file, kv.first.Mark()), "map keys must be plain names");
        const std::string key = kv.first.Scalar();
        if (n.find(key))
          throw InputError(mark_location(file, kv.first.Mark()), "duplicate key '" + key + "'");
        n.map.emplace_back(key, convert(kv.second, file));
        Node& value = n.map.back().second;
        value.key_loc = mark_location(file, kv.first.Mark());
        // A null value has no mark of its own; use the key's.
        if (value.kind == Node::Kind::Null) value.loc = value.key_loc;
      }
      break;
    default:
      n.kind = Node::Kind::Null;
  }
  return n;
}

std::string read_text(const fs::path& file, const Location& from) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    const std::string what = "cannot open config file '" + file.string() + "'";
    if (from.file.empty()) throw InputError(what);
    throw InputError(from, what);
  }
  check_file_size(file, uint64_t{64} << 20);
  std::ifstream in(file, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in && !in.eof()) throw InputError(Location{file.string()}, "cannot read file");
  return ss.str();
}

Node load_recursive(const fs::path& file, const Location& from, std::vector<fs::path>& stack) {
  const fs::path canon = fs::weakly_canonical(file);
  if (std::find(stack.begin(), stack.end(), canon) != stack.end())
    throw InputError(from, "include cycle through '" + file.string() + "'");
  stack.push_back(canon);
  Node own = parse(read_text(file, from), file.string());
  if (own.kind == Node::Kind::Null) own.kind = Node::Kind::Map;
  if (own.kind != Node::Kind::Map) throw InputError(own.loc, "a config file must be a map of sections");

  Node result;
  result.kind = Node::Kind::Map;
  result.loc = own.loc;
  if (const Node* defaults = own.find("defaults")) {
    std::vector<const Node*> entries;
    if (defaults->kind == Node::Kind::Scalar)
      entries.push_back(defaults);
    else if (defaults->kind == Node::Kind::Seq)
      for (const auto& e : defaults->seq) entries.push_back(&e);
    else
      throw InputError(defaults->loc, "defaults: expected a file name or a list of file names");
    for (const Node* e : entries) {
      if (e->kind != Node::Kind::Scalar) throw InputError(e->loc, "defaults: expected a file name");
      fs::path inc = e->scalar;
      if (inc.is_relative()) inc = file.parent_path() / inc;
      merge(result, load_recursive(inc, e->loc, stack));
    }
    own.map.erase(
        std::remove_if(own.map.begin(), own.map.end(), [](const auto& kv) { return kv.first == "defaults"; }),
        own.map.end());
  }
  merge(result, own);
  stack.pop_back();
  return result;
}

void emit(YAML::Emitter& out, const Node& n) {
  switch (n.kind) {
    case Node::Kind::Null:
      out << YAML::Null;
      break;
    case Node::Kind::Scalar:
      if (n.quoted)
        out << YAML::DoubleQuoted << n.scalar;
      else
        out << n.scalar;
      break;
    case Node::Kind::Seq: {
      const bool flat =
          std::all_of(n.seq.begin(), n.seq.end(), [](const Node& e) { return e.kind == Node::Kind::Scalar; });
      if (flat) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& e : n.seq) emit(out, e);
      out << YAML::EndSeq;
      break;
    }
    case Node::Kind::Map:
      out << YAML::BeginMap;
      for (const auto& [k, v] : n.map) {
        out << YAML::Key << k << YAML::Value;
        emit(out, v);
      }
      out << YAML::EndMap;
      break;
  }
}

}  // namespace

Node parse(const std::string& text, const std::string& file) {
  try {
    return convert(YAML::Load(text), file);
  } catch (const YAML::Exception& e) {
    throw InputError(mark_location(file, e.mark), "YAML syntax error: " + e.msg);
  }
}

Node load_file(const fs::path& file) {
  std::vector<fs::path> stack;
  return load_recursive(file, Location{}, stack);
}

void merge(Node& base, const Node& over) {
  if (base.kind == Node::Kind::Map && over.kind == Node::Kind::Map) {
    for (const auto& [k, v] : over.map) {
      if (Node* existing = base.find(k))
        merge(*existing, v);
      else
        base.map.emplace_back(k, v);
    }
    return;
  }
  base = over;
}

void apply_override(Node& root, std::string_view assignment) {
  const Location where{"--set " + std::string(assignment)};
  const size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) throw InputError(where, "expected key.path=value");
  const std::string path(assignment.substr(0, eq));
  Node value = parse(std::string(assignment.substr(eq + 1)), where.file);
  // Every node of the override carries the command-line location.
  std::vector<Node*> todo{&value};
  while (!todo.empty()) {
    Node* n = todo.back();
    todo.pop_back();
    n->loc = where;
    n->key_loc = where;
    for (auto& [k, v] : n->map) todo.push_back(&v);
    for (auto& v : n->seq) todo.push_back(&v);
  }
  if (value.kind == Node::Kind::Null) value = Node::make_scalar("", where);

  Node* cur = &root;
  size_t start = 0;
  while (true) {
    const size_t dot = path.find('.', start);
    const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw InputError(where, "empty key in '" + path + "'");
    const bool last = dot == std::string::npos;
    if (cur->kind == Node::Kind::Seq) {
      size_t idx = 0;
      auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), idx);
      if (ec != std::errc() || p != part.data() + part.size() || idx >= cur->seq.size())
        throw InputError(where, "'" + part + "' is not an index of the list (size " +
                                    std::to_string(cur->seq.size()) + ")");
      if (last) {
        cur->seq[idx] = value;
        return;
      }
      cur = &cur->seq[idx];
    } else {
      if (cur->kind != Node::Kind::Map && cur->kind != Node::Kind::Null)
        throw InputError(where, "'" + part + "' is inside a value that is not a map");
      if (last) {
        cur->set(part, value);
        return;
      }
      Node* next = cur->find(part);
      if (!next) {
        Node fresh;
        fresh.kind = Node::Kind::Map;
        fresh.loc = where;
        next = &cur->set(part, std::move(fresh));
      }
      cur = next;
    }
    start = dot + 1;
  }
}

std::string to_yaml(const Node& node) {
  YAML::Emitter out;
  out.SetIndent(2);
  emit(out, node);
  return std::string(out.c_str()) + "\n";
}

namespace detail {
namespace {

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string join_path(const std::string& base, std::string_view key) {
  return base.empty() ? std::string(key) : base + "." + std::string(key);
}

const char* kind_name(Node::Kind k) {
  switch (k) {
    case Node::Kind::Null:
      return "nothing";
    case Node::Kind::Scalar:
      return "a value";
    case Node::Kind::Map:
      return "a map";
    case Node::Kind::Seq:
      return "a list";
  }
  return "?";
}

std::string fmt_double(double v) {
  return fmt::format("{}", v);
}

// True when YAML would read the plain scalar as a bool, null or number.
bool reads_as_non_string(const std::string& t) {
  if (t.empty() || t == "true" || t == "false" || t == "True" || t == "False" || t == "null" || t == "~" ||
      t == "yes" || t == "no")
    return true;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

std::string range_text(const Spec& s) {
  if (s.min && s.max) return fmt::format("[{}, {}]", *s.min, *s.max);
  if (s.min) return fmt::format("{} {}", s.exclusive_min ? ">" : ">=", *s.min);
  if (s.max) return fmt::format("<= {}", *s.max);
  return {};
}

class Reader final : public Visitor {
 public:
  Reader(const Node& root, std::vector<std::string>& errors) : errors_(errors) {
    frames_.push_back(Frame{&root, "", {}, {}});
    if (root.kind != Node::Kind::Map && root.kind != Node::Kind::Null)
      fail(root.loc, "", "a config must be a map of sections");
  }

  void field(std::string_view key, bool& v, const Spec& s) override {
    if (const Node* n = scalar(key, s, "true or false")) {
      if (n->scalar == "true" || n->scalar == "True")
        v = true;
      else if (n->scalar == "false" || n->scalar == "False")
        v = false;
      else
        bad(*n, key, "expected true or false, got '" + n->scalar + "'");
    }
  }
  void field(std::string_view key, int& v, const Spec& s) override {
    int64_t wide = v;
    if (integer(key, s, wide)) {
      if (wide < INT32_MIN || wide > INT32_MAX)
        bad(*last_, key, "integer out of range");
      else
        v = static_cast<int>(wide);
    }
  }
  void field(std::string_view key, int64_t& v, const Spec& s) override { integer(key, s, v); }
  void field(std::string_view key, uint64_t& v, const Spec& s) override {
    if (const Node* n = scalar(key, s, "a non-negative integer")) {
      uint64_t out = 0;
      if (!parse_uint(n->scalar, out))
        bad(*n, key, "expected a non-negative integer, got '" + n->scalar + "'");
      else if (check_range(*n, key, s, static_cast<double>(out)))
        v = out;
    }
  }
  void field(std::string_view key, double& v, const Spec& s) override {
    if (const Node* n = scalar(key, s, "a number")) {
      double out = 0;
      if (!parse_double(n->scalar, out))
        bad(*n, key, "expected a number, got '" + n->scalar + "'");
      else if (check_range(*n, key, s, out))
        v = out;
    }
  }
  void field(std::string_view key, std::string& v, const Spec& s) override {
    if (const Node* n = scalar(key, s, "a string")) {
      if (!s.choices.empty() && std::find(s.choices.begin(), s.choices.end(), n->scalar) == s.choices.end()) {
        std::string list;
        for (const auto& c : s.choices) list += (list.empty() ? "" : ", ") + c;
        bad(*n, key, "'" + n->scalar + "' is not one of: " + list);
      } else {
        v = n->scalar;
      }
    }
  }
  void field(std::string_view key, FilePath& v, const Spec& s) override {
    if (const Node* n = scalar(key, s, "a file path")) {
      v.text = n->scalar;
      fs::path p = n->scalar;
      if (p.is_relative() && !n->loc.file.empty() && n->loc.line > 0)
        p = fs::path(n->loc.file).parent_path() / p;
      v.resolved = p.lexically_normal();
      std::error_code ec;
      if (s.must_exist && !v.text.empty() && !fs::exists(v.resolved, ec))
        bad(*n, key, "file not found: '" + v.resolved.string() + "'");
    }
  }
  void field(std::string_view key, std::vector<double>& v, const Spec& s) override {
    numbers(
        key, s, v, [&](const Node& e, double& out) { return parse_double(e.scalar, out); }, "numbers");
  }
  void field(std::string_view key, std::vector<int>& v, const Spec& s) override {
    numbers(
        key, s, v,
        [&](const Node& e, int& out) {
          int64_t w = 0;
          if (!parse_int(e.scalar, w) || w < INT32_MIN || w > INT32_MAX) return false;
          out = static_cast<int>(w);
          return true;
        },
        "integers");
  }
  void field(std::string_view key, std::vector<std::string>& v, const Spec& s) override {
    const Node* n = child(key, s);
    if (!n) return;
    if (n->kind != Node::Kind::Seq)
      return bad(*n, key, std::string("expected a list of strings, got ") + kind_name(n->kind));
    std::vector<std::string> out;
    for (const auto& e : n->seq) {
      if (e.kind != Node::Kind::Scalar) return bad(e, key, "expected a string in the list");
      out.push_back(e.scalar);
    }
    v = std::move(out);
  }

  void finish() { close_frame(frames_.front()); }

 protected:
  bool begin_section(std::string_view key, std::string_view) override {
    const Node* n = child(key, Spec{});
    if (n && n->kind != Node::Kind::Map && n->kind != Node::Kind::Null) {
      bad(*n, key, std::string("expected a map, got ") + kind_name(n->kind));
      n = nullptr;
    }
    frames_.push_back(
        Frame{n && n->kind == Node::Kind::Map ? n : nullptr, join_path(top().path, key), {}, {}});
    return true;
  }
  void end_section() override {
    close_frame(frames_.back());
    frames_.pop_back();
  }
  size_t begin_list(std::string_view key, std::string_view, size_t current, bool& replace) override {
    const Node* n = child(key, Spec{});
    lists_.push_back(ListFrame{nullptr, join_path(top().path, key)});
    if (!n) return current;
    if (n->kind != Node::Kind::Seq) {
      bad(*n, key, std::string("expected a list, got ") + kind_name(n->kind));
      return current;
    }
    lists_.back().node = n;
    replace = true;
    return n->seq.size();
  }
  bool begin_item(size_t index) override {
    const ListFrame& l = lists_.back();
    const Node* item = l.node ? &l.node->seq[index] : nullptr;
    const std::string path = l.path + "." + std::to_string(index);
    if (item && item->kind != Node::Kind::Map) {
      fail(item->loc, path, std::string("expected a map, got ") + kind_name(item->kind));
      item = nullptr;
    }
    frames_.push_back(Frame{item, path, {}, {}});
    return true;
  }
  void end_item() override {
    close_frame(frames_.back());
    frames_.pop_back();
  }
  void end_list() override { lists_.pop_back(); }

 private:
  struct Frame {
    const Node* node;
    std::string path;
    std::set<std::string> used;
    std::vector<std::string> known;
  };
  struct ListFrame {
    const Node* node;
    std::string path;
  };

  Frame& top() { return frames_.back(); }

  void fail(const Location& loc, const std::string& path, const std::string& what) {
    errors_.push_back(loc.str() + ": " + (path.empty() ? "" : path + ": ") + what);
  }
  void bad(const Node& n, std::string_view key, const std::string& what) {
    fail(n.loc, join_path(top().path, key), what);
  }

  const Node* child(std::string_view key, const Spec& s) {
    Frame& f = top();
    f.known.emplace_back(key);
    const Node* n = f.node ? f.node->find(key) : nullptr;
    if (n) f.used.insert(std::string(key));
    // A required key must be written in its section when the section itself is written.
    if (!n && s.required && f.node) fail(f.node->loc, join_path(f.path, key), "missing required key");
    last_ = n;
    return n;
  }

  const Node* scalar(std::string_view key, const Spec& s, const char* expected) {
    const Node* n = child(key, s);
    if (!n) return nullptr;
    if (n->kind != Node::Kind::Scalar) {
      bad(*n, key, std::string("expected ") + expected + ", got " + kind_name(n->kind));
      return nullptr;
    }
    return n;
  }

  static bool parse_int(const std::string& t, int64_t& out) {
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
    return ec == std::errc() && p == t.data() + t.size() && !t.empty();
  }
  static bool parse_uint(const std::string& t, uint64_t& out) {
    if (!t.empty() && t[0] == '-') return false;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
    return ec == std::errc() && p == t.data() + t.size() && !t.empty();
  }
  static bool parse_double(const std::string& t, double& out) {
    if (t.empty()) return false;
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(out);
  }

  bool integer(std::string_view key, const Spec& s, int64_t& v) {
    const Node* n = scalar(key, s, "an integer");
    if (!n) return false;
    int64_t out = 0;
    if (!parse_int(n->scalar, out)) {
      bad(*n, key, "expected an integer, got '" + n->scalar + "'");
      return false;
    }
    if (!check_range(*n, key, s, static_cast<double>(out))) return false;
    v = out;
    return true;
  }

  bool check_range(const Node& n, std::string_view key, const Spec& s, double x) {
    const bool low = s.min && (s.exclusive_min ? x <= *s.min : x < *s.min);
    const bool high = s.max && x > *s.max;
    if (low || high) {
      bad(n, key, "value " + n.scalar + " is out of range " + range_text(s));
      return false;
    }
    return true;
  }

  template <class E, class Parse>
  void numbers(std::string_view key, const Spec& s, std::vector<E>& v, Parse parse, const char* what) {
    const Node* n = child(key, s);
    if (!n) return;
    if (n->kind != Node::Kind::Seq)
      return bad(*n, key, std::string("expected a list of ") + what + ", got " + kind_name(n->kind));
    std::vector<E> out;
    for (const auto& e : n->seq) {
      E x{};
      if (e.kind != Node::Kind::Scalar || !parse(e, x))
        return bad(e, key, std::string("expected a list of ") + what + ", found '" + e.scalar + "'");
      if (!check_range(e, key, s, static_cast<double>(x))) return;
      out.push_back(x);
    }
    v = std::move(out);
  }

  void close_frame(const Frame& f) {
    if (!f.node || f.node->kind != Node::Kind::Map) return;
    for (const auto& [k, v] : f.node->map) {
      if (f.used.count(k)) continue;
      std::string hint;
      size_t best = 3;
      for (const auto& cand : f.known) {
        const size_t d = edit_distance(k, cand);
        if (d < best) {
          best = d;
          hint = cand;
        }
      }
      // Unknown keys are reported where the key was written.
      fail(v.key_loc.line > 0 ? v.key_loc : v.loc, join_path(f.path, k),
           "unknown key" + (hint.empty() ? std::string() : " (did you mean '" + hint + "'?)"));
    }
  }

  std::vector<std::string>& errors_;
  std::vector<Frame> frames_;
  std::vector<ListFrame> lists_;
  const Node* last_ = nullptr;
};

class Writer final : public Visitor {
 public:
  explicit Writer(Node& root) { stack_.push_back(&root); }

  void field(std::string_view key, bool& v, const Spec&) override { put(key, v ? "true" : "false"); }
  void field(std::string_view key, int& v, const Spec&) override { put(key, std::to_string(v)); }
  void field(std::string_view key, int64_t& v, const Spec&) override { put(key, std::to_string(v)); }
  void field(std::string_view key, uint64_t& v, const Spec&) override { put(key, std::to_string(v)); }
  void field(std::string_view key, double& v, const Spec&) override { put(key, fmt_double(v)); }
  void field(std::string_view key, std::string& v, const Spec&) override { put(key, v, true); }
  void field(std::string_view key, FilePath& v, const Spec&) override { put(key, v.text, true); }
  void field(std::string_view key, std::vector<double>& v, const Spec&) override { seq(key, v, fmt_double); }
  void field(std::string_view key, std::vector<int>& v, const Spec&) override {
    seq(key, v, [](int x) { return std::to_string(x); });
  }
  void field(std::string_view key, std::vector<std::string>& v, const Spec&) override {
    Node& s = open(key, Node::Kind::Seq);
    for (const auto& x : v) {
      s.seq.push_back(Node::make_scalar(x));
      s.seq.back().quoted = true;
    }
  }

 protected:
  bool begin_section(std::string_view key, std::string_view) override {
    stack_.push_back(&open(key, Node::Kind::Map));
    return true;
  }
  void end_section() override { stack_.pop_back(); }
  size_t begin_list(std::string_view key, std::string_view, size_t current, bool&) override {
    stack_.push_back(&open(key, Node::Kind::Seq));
    return current;
  }
  bool begin_item(size_t) override {
    Node item;
    item.kind = Node::Kind::Map;
    stack_.back()->seq.push_back(std::move(item));
    stack_.push_back(&stack_.back()->seq.back());
    return true;
  }
  void end_item() override { stack_.pop_back(); }
  void end_list() override { stack_.pop_back(); }

 private:
  Node& open(std::string_view key, Node::Kind kind) {
    Node n;
    n.kind = kind;
    return stack_.back()->set(std::string(key), std::move(n));
  }
  void put(std::string_view key, const std::string& text, bool quoted = false) {
    Node n = Node::make_scalar(text);
    // Quote only strings that YAML would otherwise read as something else.
    n.quoted = quoted && reads_as_non_string(text);
    stack_.back()->set(std::string(key), std::move(n));
  }
  template <class V, class F>
  void seq(std::string_view key, const std::vector<V>& v, F f) {
    Node& s = open(key, Node::Kind::Seq);
    for (const auto& x : v) s.seq.push_back(Node::make_scalar(f(x)));
  }
  std::vector<Node*> stack_;
};

class Describer final : public Visitor {
 public:
  explicit Describer(std::string& out) : out_(out) {}

  void field(std::string_view key, bool& v, const Spec& s) override {
    line(key, "bool", v ? "true" : "false", s);
  }
  void field(std::string_view key, int& v, const Spec& s) override { line(key, "int", std::to_string(v), s); }
  void field(std::string_view key, int64_t& v, const Spec& s) override {
    line(key, "int", std::to_string(v), s);
  }
  void field(std::string_view key, uint64_t& v, const Spec& s) override {
    line(key, "uint", std::to_string(v), s);
  }
  void field(std::string_view key, double& v, const Spec& s) override {
    line(key, "number", fmt_double(v), s);
  }
  void field(std::string_view key, std::string& v, const Spec& s) override {
    line(key, "string", "'" + v + "'", s);
  }
  void field(std::string_view key, FilePath& v, const Spec& s) override {
    line(key, "path", "'" + v.text + "'", s);
  }
  void field(std::string_view key, std::vector<double>& v, const Spec& s) override {
    line(key, "[number]", list(v, fmt_double), s);
  }
  void field(std::string_view key, std::vector<int>& v, const Spec& s) override {
    line(key, "[int]", list(v, [](int x) { return std::to_string(x); }), s);
  }
  void field(std::string_view key, std::vector<std::string>& v, const Spec& s) override {
    line(key, "[string]", list(v, [](const std::string& x) { return x; }), s);
  }

 protected:
  bool begin_section(std::string_view key, std::string_view d) override {
    path_.push_back(std::string(key));
    if (!d.empty()) out_ += prefix() + "  (section) " + std::string(d) + "\n";
    return true;
  }
  void end_section() override { path_.pop_back(); }
  size_t begin_list(std::string_view key, std::string_view d, size_t, bool&) override {
    path_.push_back(std::string(key) + "[]");
    if (!d.empty()) out_ += prefix() + "  (list) " + std::string(d) + "\n";
    return 0;
  }
  bool begin_item(size_t) override { return true; }
  void end_item() override {}
  void end_list() override { path_.pop_back(); }
  bool documenting() const override { return true; }

 private:
  std::string prefix() const {
    std::string p;
    for (const auto& s : path_) p += (p.empty() ? "" : ".") + s;
    return p;
  }
  template <class V, class F>
  static std::string list(const std::vector<V>& v, F f) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + f(v[i]);
    return s + "]";
  }
  void line(std::string_view key, const char* type, const std::string& def, const Spec& s) {
    std::string k = prefix();
    k += (k.empty() ? "" : ".") + std::string(key);
    std::string constraint = range_text(s);
    if (!s.choices.empty()) {
      constraint = "one of ";
      for (size_t i = 0; i < s.choices.size(); ++i) constraint += (i ? "|" : "") + s.choices[i];
    }
    if (s.required) constraint += constraint.empty() ? "required" : ", required";
    if (s.must_exist) constraint += constraint.empty() ? "must exist" : ", must exist";
    out_ += fmt::format("{:<40} {:<9} {:<14} {:<18} {}{}\n", k, type, def, constraint, s.doc,
                        s.unit.empty() ? "" : " [" + s.unit + "]");
  }
  std::string& out_;
  std::vector<std::string> path_;
};

}  // namespace

std::unique_ptr<Visitor> make_reader(const Node& root, std::vector<std::string>& errors) {
  return std::make_unique<Reader>(root, errors);
}
std::unique_ptr<Visitor> make_writer(Node& out) {
  return std::make_unique<Writer>(out);
}
std::unique_ptr<Visitor> make_describer(std::string& out) {
  return std::make_unique<Describer>(out);
}
void finish_reader(Visitor& reader) {
  static_cast<Reader&>(reader).finish();
}

void throw_if_errors(const std::vector<std::string>& errors) {
  if (errors.empty()) return;
  std::string all;
  for (const auto& e : errors) all += (all.empty() ? "" : "\n") + e;
  throw InputError(all);
}

}  // namespace detail
}  // namespace bml::cfg
