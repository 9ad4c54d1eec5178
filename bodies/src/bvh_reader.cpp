#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <set>

#include "bml/bodies/bvh.hpp"
#include "bml/bodies/motion_clip.hpp"
#include "bml/core/error.hpp"
#include "bml/core/files.hpp"

namespace bml::bodies {
namespace {

constexpr long kMaxFrames = 10'000'000;
constexpr int kMaxJoints = 1000;

struct Token {
  std::string_view text;
  int line = 0;
  int col = 0;
};

// Whitespace-separated tokens with positions; braces are tokens of their own.
class Lexer {
 public:
  Lexer(std::string_view text, std::string origin) : text_(text), origin_(std::move(origin)) {}

  [[noreturn]] void fail(int line, int col, const std::string& what) const {
    throw InputError(Location{origin_, line, col}, what);
  }
  [[noreturn]] void fail(const Token& at, const std::string& what) const { fail(at.line, at.col, what); }

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  Token next(const char* expecting) {
    skip_space();
    if (pos_ >= text_.size()) fail(line_, col_, std::string("unexpected end of file, expected ") + expecting);
    Token t{{}, line_, col_};
    const size_t start = pos_;
    if (text_[pos_] == '{' || text_[pos_] == '}') {
      advance();
    } else {
      while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '{' && text_[pos_] != '}')
        advance();
    }
    t.text = text_.substr(start, pos_ - start);
    return t;
  }
  void expect(std::string_view word) {
    const Token t = next(std::string(word).c_str());
    if (t.text != word) fail(t, "expected '" + std::string(word) + "', found '" + std::string(t.text) + "'");
  }
  double number(const char* what) {
    const Token t = next(what);
    return parse_number(t, what);
  }
  double parse_number(const Token& t, const char* what) const {
    std::string_view s = t.text;
    if (!s.empty() && s[0] == '+') s.remove_prefix(1);
    double v = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(t, std::string("expected a number for ") + what + ", found '" + std::string(t.text) + "'");
    if (!std::isfinite(v)) fail(t, std::string("non-finite ") + what + " '" + std::string(t.text) + "'");
    return v;
  }
  // The rest of the text from the current position, and where it starts.
  std::string_view rest(int& line) {
    line = line_;
    return text_.substr(pos_);
  }
  const std::string& origin() const { return origin_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void advance() {
    if (text_[pos_] == '\n') {
      ++line_;
      col_ = 1;
    } else {
      ++col_;
    }
    ++pos_;
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) advance();
  }

  std::string_view text_;
  std::string origin_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

BvhChannel parse_channel(const Lexer& lex, const Token& t) {
  static const std::pair<std::string_view, BvhChannel> kNames[] = {
      {"Xposition", BvhChannel::kXposition}, {"Yposition", BvhChannel::kYposition},
      {"Zposition", BvhChannel::kZposition}, {"Xrotation", BvhChannel::kXrotation},
      {"Yrotation", BvhChannel::kYrotation}, {"Zrotation", BvhChannel::kZrotation}};
  for (const auto& [name, ch] : kNames)
    if (t.text == name) return ch;
  lex.fail(t, "unknown channel '" + std::string(t.text) + "'");
}

// Reads "{ OFFSET .. CHANNELS .. (JOINT ..| End Site ..)* }" for a joint whose name was read.
void parse_joint(Lexer& lex, BvhMotion& m, std::set<std::string>& names, const Token& name, int parent,
                 int& channel_count) {
  if (!names.insert(std::string(name.text)).second)
    lex.fail(name, "duplicate joint name '" + std::string(name.text) + "'");
  if (static_cast<int>(m.joints.size()) >= kMaxJoints) lex.fail(name, "too many joints");
  const int self = static_cast<int>(m.joints.size());
  m.joints.push_back({});
  m.joints[self].name = std::string(name.text);
  m.joints[self].parent = parent;
  lex.expect("{");
  lex.expect("OFFSET");
  Eigen::Vector3d offset;
  for (int i = 0; i < 3; ++i) offset[i] = lex.number("OFFSET");
  m.joints[self].offset = offset;

  // Channels: the root needs some; joints may have 0, 3 or 6.
  const Token ch = lex.next("CHANNELS");
  if (ch.text != "CHANNELS") lex.fail(ch, "expected 'CHANNELS', found '" + std::string(ch.text) + "'");
  const Token count_tok = lex.next("channel count");
  const double count = lex.parse_number(count_tok, "channel count");
  if (count != std::floor(count) || count < 0 || count > 6)
    lex.fail(count_tok, "channel count must be 0 to 6, found '" + std::string(count_tok.text) + "'");
  m.joints[self].first_channel = channel_count;
  std::set<BvhChannel> seen;
  for (int i = 0; i < static_cast<int>(count); ++i) {
    const Token c = lex.next("a channel name");
    const BvhChannel channel = parse_channel(lex, c);
    if (!seen.insert(channel).second) lex.fail(c, "repeated channel '" + std::string(c.text) + "'");
    m.joints[self].channels.push_back(channel);
  }
  channel_count += static_cast<int>(count);

  // Children and end sites until the closing brace.
  while (true) {
    const Token t = lex.next("JOINT, End Site or '}'");
    if (t.text == "}") break;
    if (t.text == "JOINT") {
      const Token child = lex.next("a joint name");
      if (child.text == "{" || child.text == "}") lex.fail(child, "joint without a name");
      parse_joint(lex, m, names, child, self, channel_count);
    } else if (t.text == "End") {
      lex.expect("Site");
      lex.expect("{");
      lex.expect("OFFSET");
      Eigen::Vector3d site;
      for (int i = 0; i < 3; ++i) site[i] = lex.number("End Site OFFSET");
      lex.expect("}");
      m.joints[self].has_end_site = true;
      m.joints[self].end_site = site;
    } else {
      lex.fail(t, "expected JOINT, End Site or '}', found '" + std::string(t.text) + "'");
    }
  }
}

// The frame lines of the MOTION section, one row per non-empty line.
void parse_frames(Lexer& lex, BvhMotion& m, long frames, int channels) {
  int line = 0;
  const std::string_view rest = lex.rest(line);
  m.frames.resize(frames, channels);
  long row = 0;
  size_t pos = 0;
  // The rest starts at the end of the "Frame Time:" line, which holds no values.
  while (pos <= rest.size()) {
    size_t end = rest.find('\n', pos);
    if (end == std::string_view::npos) end = rest.size();
    std::string_view text = rest.substr(pos, end - pos);
    int col = 1;
    int values = 0;
    size_t i = 0;
    bool blank = true;
    while (i < text.size()) {
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r')) ++i;
      if (i >= text.size()) break;
      const size_t start = i;
      while (i < text.size() && text[i] != ' ' && text[i] != '\t' && text[i] != '\r') ++i;
      col = static_cast<int>(start) + 1;
      const Token tok{text.substr(start, i - start), line, col};
      if (row >= frames) lex.fail(tok, "more frame lines than the " + std::to_string(frames) + " declared");
      blank = false;
      if (values >= channels)
        lex.fail(tok,
                 "frame " + std::to_string(row) + " has more than " + std::to_string(channels) + " values");
      m.frames(row, values++) = lex.parse_number(tok, "a channel value");
    }
    if (!blank) {
      if (values != channels)
        lex.fail(line, static_cast<int>(text.size()) + 1,
                 "frame " + std::to_string(row) + " has " + std::to_string(values) + " values, expected " +
                     std::to_string(channels));
      ++row;
    }
    ++line;
    pos = end + 1;
  }
  if (row != frames)
    lex.fail(line - 1, 1,
             "truncated motion: " + std::to_string(frames) + " frames declared, " + std::to_string(row) +
                 " found");
}

Eigen::Matrix3d axis_rotation(BvhChannel c, double degrees) {
  const double r = degrees * M_PI / 180.0;
  switch (c) {
    case BvhChannel::kXrotation:
      return Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()).toRotationMatrix();
    case BvhChannel::kYrotation:
      return Eigen::AngleAxisd(r, Eigen::Vector3d::UnitY()).toRotationMatrix();
    default:
      return Eigen::AngleAxisd(r, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
}

}  // namespace

int BvhMotion::find(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

BvhPose BvhMotion::pose(int t) const {
  BvhPose p;
  p.rotation.resize(joints.size());
  p.position.resize(joints.size());
  for (size_t j = 0; j < joints.size(); ++j) {
    const BvhJoint& joint = joints[j];
    // Local transform: offset plus position channels, rotations in channel order.
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = joint.offset;
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = t < 0 ? 0.0 : frames(t, joint.first_channel + static_cast<int>(c));
      switch (joint.channels[c]) {
        case BvhChannel::kXposition:
          translation.x() += v;
          break;
        case BvhChannel::kYposition:
          translation.y() += v;
          break;
        case BvhChannel::kZposition:
          translation.z() += v;
          break;
        default:
          local = local * axis_rotation(joint.channels[c], v);
      }
    }
    if (joint.parent < 0) {
      p.rotation[j] = local;
      p.position[j] = translation;
    } else {
      p.rotation[j] = p.rotation[joint.parent] * local;
      p.position[j] = p.position[joint.parent] + p.rotation[joint.parent] * translation;
    }
  }
  return p;
}

BvhMotion parse_bvh(std::string_view text, const std::string& origin) {
  Lexer lex(text, origin);
  BvhMotion m;
  m.origin = origin;
  lex.expect("HIERARCHY");
  lex.expect("ROOT");
  const Token root = lex.next("the root joint name");
  std::set<std::string> names;
  int channels = 0;
  parse_joint(lex, m, names, root, -1, channels);
  if (channels == 0) lex.fail(root, "the skeleton has no channels");

  // MOTION header: frame count and frame time.
  const Token motion = lex.next("MOTION");
  if (motion.text == "ROOT") lex.fail(motion, "more than one ROOT is not supported");
  if (motion.text != "MOTION")
    lex.fail(motion, "expected 'MOTION', found '" + std::string(motion.text) + "'");
  lex.expect("Frames:");
  const Token ft = lex.next("the frame count");
  const double frames = lex.parse_number(ft, "the frame count");
  if (frames != std::floor(frames) || frames < 1 || frames > kMaxFrames)
    lex.fail(ft, "frame count must be 1 to " + std::to_string(kMaxFrames) + ", found '" +
                     std::string(ft.text) + "'");
  lex.expect("Frame");
  lex.expect("Time:");
  const Token dt = lex.next("the frame time");
  m.frame_time = lex.parse_number(dt, "the frame time");
  if (!(m.frame_time >= 1.0 / kMaxFps && m.frame_time <= 1.0 / kMinFps))
    lex.fail(dt, "absurd frame time " + std::string(dt.text) + " s (frame rate must be " +
                     std::to_string(int(kMinFps)) + " to " + std::to_string(int(kMaxFps)) + " fps)");
  parse_frames(lex, m, static_cast<long>(frames), channels);
  return m;
}

BvhMotion load_bvh(const std::filesystem::path& path) {
  return parse_bvh(read_file(path, uint64_t{1} << 31), path.string());
}

}  // namespace bml::bodies
