#pragma once
// Strict YAML configs with a declared schema.
//
// A config struct declares its schema once, in a visit() member:
//
//   struct SensorConfig {
//     std::string model = "os1-128";
//     int columns = 1024;
//     template <class V> void visit(V& v) {
//       v.field("model", model, cfg::doc("built-in name or calibration file"));
//       v.field("columns", columns, cfg::doc("columns per revolution").range(1, 8192));
//     }
//   };
//
// The same visit() reads a located YAML tree (unknown keys, wrong types,
// out-of-range values and missing files are errors "file:line:col: key.path:
// what is wrong"), writes the resolved config back, and documents the schema.
// Files may list includes under `defaults:`; `--set a.b=value` overrides apply
// on top.
#include <bml/core/error.hpp>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bml::cfg {

// A parsed YAML value with the place it came from.
struct Node {
  enum class Kind { Null, Scalar, Map, Seq };
  Kind kind = Kind::Null;
  std::string scalar;
  bool quoted = false;
  std::vector<std::pair<std::string, Node>> map;
  std::vector<Node> seq;
  Location loc;
  Location key_loc;  // where the key naming this node was written (map entries only)

  const Node* find(std::string_view key) const;
  Node* find(std::string_view key);
  // Sets (or replaces) a map entry; turns a Null node into a map.
  Node& set(const std::string& key, Node value);
  static Node make_scalar(std::string value, Location loc = {});
};

// Parses YAML text; syntax errors are InputErrors located in `file`.
Node parse(const std::string& text, const std::string& file);
// Reads a file and resolves its `defaults:` includes (paths relative to it).
Node load_file(const std::filesystem::path& file);
// Map entries of `over` replace or merge into `base`; anything else replaces.
void merge(Node& base, const Node& over);
// Applies "a.b.c=value" (value parsed as YAML); sequence items by index.
void apply_override(Node& root, std::string_view assignment);
// Emits YAML.
std::string to_yaml(const Node& node);

// What a field accepts, for checking and for documentation.
struct Spec {
  std::string doc;
  std::string unit;
  std::optional<double> min, max;
  bool exclusive_min = false;
  std::vector<std::string> choices;
  bool required = false;
  bool must_exist = false;

  Spec& range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  Spec& at_least(double lo) {
    min = lo;
    return *this;
  }
  Spec& above(double lo) {
    min = lo;
    exclusive_min = true;
    return *this;
  }
  Spec& at_most(double hi) {
    max = hi;
    return *this;
  }
  Spec& one_of(std::vector<std::string> c) {
    choices = std::move(c);
    return *this;
  }
  Spec& in(std::string u) {
    unit = std::move(u);
    return *this;
  }
  Spec& needed() {
    required = true;
    return *this;
  }
  Spec& existing() {
    must_exist = true;
    return *this;
  }
};
inline Spec doc(std::string text) {
  Spec s;
  s.doc = std::move(text);
  return s;
}

// A path written in a config: `text` as written, `resolved` relative to the
// directory of the file that wrote it (or the working directory for --set).
struct FilePath {
  std::string text;
  std::filesystem::path resolved;
  bool empty() const { return text.empty(); }
};

// Base of the three visitors. Config structs call field/section/list.
class Visitor {
 public:
  virtual ~Visitor() = default;
  virtual void field(std::string_view key, bool& v, const Spec& s) = 0;
  virtual void field(std::string_view key, int& v, const Spec& s) = 0;
  virtual void field(std::string_view key, int64_t& v, const Spec& s) = 0;
  virtual void field(std::string_view key, uint64_t& v, const Spec& s) = 0;
  virtual void field(std::string_view key, double& v, const Spec& s) = 0;
  virtual void field(std::string_view key, std::string& v, const Spec& s) = 0;
  virtual void field(std::string_view key, FilePath& v, const Spec& s) = 0;
  virtual void field(std::string_view key, std::vector<double>& v, const Spec& s) = 0;
  virtual void field(std::string_view key, std::vector<int>& v, const Spec& s) = 0;
  virtual void field(std::string_view key, std::vector<std::string>& v, const Spec& s) = 0;

  template <class S>
  void section(std::string_view key, S& s, std::string_view doc_text = {}) {
    if (begin_section(key, doc_text)) s.visit(*this);
    end_section();
  }
  template <class S>
  void list(std::string_view key, std::vector<S>& items, std::string_view doc_text = {}) {
    bool replace = false;
    const size_t n = begin_list(key, doc_text, items.size(), replace);
    if (replace) items.assign(n, S{});
    for (size_t i = 0; i < n; ++i) {
      if (begin_item(i)) items[i].visit(*this);
      end_item();
    }
    if (n == 0 && documenting()) {
      S prototype;
      if (begin_item(0)) prototype.visit(*this);
      end_item();
    }
    end_list();
  }

 protected:
  virtual bool begin_section(std::string_view key, std::string_view doc_text) = 0;
  virtual void end_section() = 0;
  virtual size_t begin_list(std::string_view key, std::string_view doc_text, size_t current,
                            bool& replace) = 0;
  virtual bool begin_item(size_t index) = 0;
  virtual void end_item() = 0;
  virtual void end_list() = 0;
  virtual bool documenting() const { return false; }
};

// Binds a tree to a config struct; throws one InputError listing every fault.
template <class T>
void read(const Node& root, T& config);
// The full resolved config (defaults included) as a tree.
template <class T>
Node write(T& config);
// One line per field: "key.path  type  default  constraint  doc".
template <class T>
std::string describe(T& config);

// Loads `file`, applies overrides and binds the result to `config`.
template <class T>
Node load(const std::filesystem::path& file, const std::vector<std::string>& overrides, T& config) {
  Node root = load_file(file);
  for (const auto& o : overrides) apply_override(root, o);
  read(root, config);
  return root;
}

namespace detail {
std::unique_ptr<Visitor> make_reader(const Node& root, std::vector<std::string>& errors);
std::unique_ptr<Visitor> make_writer(Node& out);
std::unique_ptr<Visitor> make_describer(std::string& out);
void finish_reader(Visitor& reader);
void throw_if_errors(const std::vector<std::string>& errors);
}  // namespace detail

template <class T>
void read(const Node& root, T& config) {
  std::vector<std::string> errors;
  auto reader = detail::make_reader(root, errors);
  config.visit(*reader);
  detail::finish_reader(*reader);
  detail::throw_if_errors(errors);
}

template <class T>
Node write(T& config) {
  Node out;
  out.kind = Node::Kind::Map;
  auto writer = detail::make_writer(out);
  config.visit(*writer);
  return out;
}

template <class T>
std::string describe(T& config) {
  std::string out;
  auto d = detail::make_describer(out);
  config.visit(*d);
  return out;
}

}  // namespace bml::cfg
