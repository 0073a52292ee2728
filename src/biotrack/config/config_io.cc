#include "biotrack/config/config_io.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string_view>

#include <Eigen/Cholesky>

#include <yaml-cpp/depthguard.h>

#include "biotrack/config/internal/visit.h"
#include "biotrack/config/internal/yaml_text.h"
#include "biotrack/core/error.h"
#include "biotrack/core/number.h"

namespace biotrack {

namespace {

void ValidateWithContext(SimConfig* c, const std::function<std::string(const std::string&)>& where);

struct Context {
  std::string file;
  std::vector<Override> overrides;
  // The override whose key is a prefix of (or equal to) `path`, if any.
  const Override* OverrideFor(const std::string& path) const {
    const Override* best = nullptr;
    for (const auto& o : overrides)
      if (path == o.key || path.rfind(o.key + ".", 0) == 0 || path.rfind(o.key + "[", 0) == 0 ||
          o.key.rfind(path + ".", 0) == 0)
        best = &o;
    return best;
  }
  std::string Where(const std::string& path, const YAML::Node& node) const {
    if (const Override* o = OverrideFor(path)) return o->origin + ": " + path;
    if (node && !node.Mark().is_null())
      return file + ":" + std::to_string(node.Mark().line + 1) + ": " + path;
    return file + ": " + path;
  }
};

std::string Describe(const YAML::Node& n) { return DescribeYamlNode(n); }

class Reader {
 public:
  Reader(const YAML::Node& node, std::string path, const Context& ctx)
      : node_(node), path_(std::move(path)), ctx_(ctx) {}

  std::string Key(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  [[noreturn]] void Fail(const std::string& key_path, const YAML::Node& at,
                         const std::string& what) const {
    throw InputError(ctx_.Where(ShortForMessage(key_path), at) + ": " + what);
  }

  YAML::Node Get(const char* key) {
    known_.push_back(key);
    if (!node_ || !node_.IsMap()) return YAML::Node();
    const YAML::Node& cnode = node_;
    YAML::Node child = cnode[key];
    return child;
  }

  double ReadNumber(const std::string& kp, const YAML::Node& n, const Rule& rule) const {
    if (!n.IsScalar()) Fail(kp, n, "expected " + std::string(rule.text) + ", found " + Describe(n));
    double x;
    if (!ParseNumber(n.Scalar(), &x))
      Fail(kp, n, "expected " + std::string(rule.text) + ", found " + Describe(n));
    if (!rule.Holds(x)) Fail(kp, n, "must be " + std::string(rule.text) + ", found " + Describe(n));
    return x;
  }

  void Number(const char* key, double& field, const Rule& rule) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    field = ReadNumber(Key(key), n, rule);
  }

  void Integer(const char* key, std::uint64_t& field) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    const std::string kp = Key(key);
    if (!n.IsScalar()) Fail(kp, n, "expected a whole number >= 0, found " + Describe(n));
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size())
      Fail(kp, n, "expected a whole number >= 0, found " + Describe(n));
    field = v;
  }

  void Pair(const char* key, std::array<double, 2>& field, const Rule& rule) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    const std::string kp = Key(key);
    if (!n.IsSequence() || n.size() != 2)
      Fail(kp, n, "expected a list of two numbers [a, b], found " + Describe(n));
    for (int i = 0; i < 2; ++i)
      field[i] = ReadNumber(kp + "[" + std::to_string(i) + "]", n[i], rule);
  }

  void Vector(const char* key, std::vector<double>& field, const Rule& rule) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    const std::string kp = Key(key);
    if (!n.IsSequence()) Fail(kp, n, "expected a list of numbers, found " + Describe(n));
    field.clear();
    for (size_t i = 0; i < n.size(); ++i)
      field.push_back(ReadNumber(kp + "[" + std::to_string(i) + "]", n[i], rule));
  }

  void Points(const char* key, std::vector<std::array<double, 2>>& field) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    const std::string kp = Key(key);
    if (!n.IsSequence()) Fail(kp, n, "expected a list of [x, y] points, found " + Describe(n));
    field.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string ip = kp + "[" + std::to_string(i) + "]";
      if (!n[i].IsSequence() || n[i].size() != 2)
        Fail(ip, n[i], "expected a point [x, y], found " + Describe(n[i]));
      field.push_back({ReadNumber(ip, n[i][0], AnyFinite()), ReadNumber(ip, n[i][1], AnyFinite())});
    }
  }

  void String(const char* key, std::string& field) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    if (!n.IsScalar()) Fail(Key(key), n, "expected a string, found " + Describe(n));
    field = n.Scalar();
  }

  template <typename E>
  void Enum(const char* key, E& field, const EnumNames<E>& names) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    std::string options;
    for (const auto& [text, value] : names)
      options += (options.empty() ? "" : " | ") + std::string(text);
    if (n.IsScalar())
      for (const auto& [text, value] : names)
        if (n.Scalar() == text) {
          field = value;
          return;
        }
    std::string hint;
    if (n.IsScalar()) {
      int best = 3;
      for (const auto& [text, value] : names) {
        const int d = EditDistance(n.Scalar(), text);
        if (d < best) {
          best = d;
          hint = std::string(" (did you mean '") + text + "'?)";
        }
      }
    }
    Fail(Key(key), n, "expected one of " + options + ", found " + Describe(n) + hint);
  }

  void Covariance(const char* key, biotrack::Covariance& field, int dim, bool optional) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    (void)optional;
    const std::string kp = Key(key);
    const std::string expect = "a list of " + std::to_string(dim) +
                               " variances (the diagonal) or " + std::to_string(dim) + " rows of " +
                               std::to_string(dim);
    if (!n.IsSequence() || static_cast<int>(n.size()) != dim)
      Fail(kp, n, "expected " + expect + ", found " + Describe(n));
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(dim, dim);
    const bool rows = n[0].IsSequence();
    for (int i = 0; i < dim; ++i) {
      const std::string ip = kp + "[" + std::to_string(i) + "]";
      if (rows) {
        if (!n[i].IsSequence() || static_cast<int>(n[i].size()) != dim)
          Fail(ip, n[i],
               "expected a row of " + std::to_string(dim) + " numbers, found " + Describe(n[i]));
        for (int j = 0; j < dim; ++j) m(i, j) = ReadNumber(ip, n[i][j], AnyFinite());
      } else {
        m(i, i) = ReadNumber(ip, n[i], Positive());
      }
    }
    if (rows) {
      if (!m.isApprox(m.transpose(), 1e-12))
        Fail(kp, n, "a covariance must be symmetric, found an asymmetric matrix");
      Eigen::LLT<Eigen::MatrixXd> llt(m);
      if (llt.info() != Eigen::Success)
        Fail(kp, n, "a covariance must be positive definite, found a matrix that is not");
    }
    field = m;
  }

  template <typename Fn>
  void Group(const char* key, Fn&& fn) {
    const YAML::Node n = Get(key);
    const std::string kp = Key(key);
    if (n && !n.IsNull() && !n.IsMap()) Fail(kp, n, "expected a map of keys, found " + Describe(n));
    Reader sub(n, kp, ctx_);
    fn(sub);
    sub.Finish();
  }

  template <typename Fn>
  void OptionalGroup(const char* key, bool& present, Fn&& fn) {
    const YAML::Node n = Get(key);
    present = n && !n.IsNull();
    if (present) Group(key, fn);
  }

  template <typename X, typename Fn>
  void List(const char* key, std::vector<X>& field, Fn&& fn) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    const std::string kp = Key(key);
    if (!n.IsSequence()) Fail(kp, n, "expected a list, found " + Describe(n));
    field.clear();
    for (size_t i = 0; i < n.size(); ++i) {
      const std::string ip = kp + "[" + std::to_string(i) + "]";
      if (!n[i].IsMap()) Fail(ip, n[i], "expected a map of keys, found " + Describe(n[i]));
      Reader sub(n[i], ip, ctx_);
      X item;
      fn(sub, item);
      sub.Finish();
      field.push_back(item);
    }
  }

  void Raw(const char* key, std::string& field) {
    const YAML::Node n = Get(key);
    if (!n || n.IsNull()) return;
    YAML::Emitter out;
    out << n;
    field = out.c_str();
  }

  void Finish() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "?";
      // yaml-cpp keeps both entries of a repeated key and lookups see only the first.
      if (!seen.insert(k).second)
        Fail(Key(k.c_str()), it->first, "given twice in the same map; expected each key once");
      bool found = false;
      for (const auto& known : known_) found = found || k == known;
      if (found) continue;
      std::string hint;
      int best = 3;
      for (const auto& known : known_) {
        const int d = EditDistance(k, known);
        if (d < best) {
          best = d;
          hint = " (did you mean '" + known + "'?)";
        }
      }
      std::string keys;
      for (const auto& known : known_) keys += (keys.empty() ? "" : ", ") + known;
      Fail(Key(k.c_str()), it->first, "unknown key" + hint + "; the keys here are: " + keys);
    }
  }

 private:
  YAML::Node node_;
  std::string path_;
  const Context& ctx_;
  std::vector<std::string> known_;
};

class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}
  void Number(const char* key, double& field, const Rule&) {
    if (std::isnan(field)) return;  // an unset optional key (plant: falls back to robot:)
    out_ << YAML::Key << key << YAML::Value << FormatNumber(field);
  }
  void Integer(const char* key, std::uint64_t& field) {
    out_ << YAML::Key << key << YAML::Value << std::to_string(field);
  }
  void Pair(const char* key, std::array<double, 2>& field, const Rule&) {
    if (std::isnan(field[0]) && std::isnan(field[1])) return;  // unset (plant:)
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq
         << FormatNumber(field[0]) << FormatNumber(field[1]) << YAML::EndSeq;
  }
  void Vector(const char* key, std::vector<double>& field, const Rule&) {
    if (field.empty()) return;
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : field) out_ << FormatNumber(x);
    out_ << YAML::EndSeq;
  }
  void Points(const char* key, std::vector<std::array<double, 2>>& field) {
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& p : field)
      out_ << YAML::Flow << YAML::BeginSeq << FormatNumber(p[0]) << FormatNumber(p[1])
           << YAML::EndSeq;
    out_ << YAML::EndSeq;
  }
  void String(const char* key, std::string& field) {
    out_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << field;
  }
  template <typename E>
  void Enum(const char* key, E& field, const EnumNames<E>& names) {
    for (const auto& [text, value] : names)
      if (value == field) out_ << YAML::Key << key << YAML::Value << text;
  }
  void Covariance(const char* key, biotrack::Covariance& m, int, bool) {
    if (m.size() == 0) return;
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    const bool diagonal = m.isApprox(Eigen::MatrixXd(m.diagonal().asDiagonal()), 0.0);
    for (int i = 0; i < m.rows(); ++i) {
      if (diagonal) {
        out_ << FormatNumber(m(i, i));
      } else {
        out_ << YAML::Flow << YAML::BeginSeq;
        for (int j = 0; j < m.cols(); ++j) out_ << FormatNumber(m(i, j));
        out_ << YAML::EndSeq;
      }
    }
    out_ << YAML::EndSeq;
  }
  template <typename Fn>
  void Group(const char* key, Fn&& fn) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    fn(*this);
    out_ << YAML::EndMap;
  }
  template <typename Fn>
  void OptionalGroup(const char* key, bool& present, Fn&& fn) {
    if (present) Group(key, fn);
  }
  template <typename X, typename Fn>
  void List(const char* key, std::vector<X>& field, Fn&& fn) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (auto& item : field) {
      out_ << YAML::Flow << YAML::BeginMap;
      fn(*this, item);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }
  void Raw(const char* key, std::string& field) {
    if (field.empty()) return;
    out_ << YAML::Key << key << YAML::Value << YAML::Load(field);
  }

 private:
  YAML::Emitter& out_;
};

}  // namespace

std::string DescribeYamlNode(const YAML::Node& n) {
  if (!n || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  return "an unreadable value";
}

std::string FormatNumber(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, ptr);
  // Keep a float look, so that YAML and ROS readers take it as a float, not an int.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string ShortForMessage(const std::string& text, size_t max) {
  if (text.size() <= max) return text;
  return text.substr(0, max / 2) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string FormatShort(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

int EditDistance(const std::string& a, const std::string& b) {
  // Far apart in length: the length difference is a lower bound, and "did you mean" asks only
  // whether the distance is small (a key of megabytes must not cost seconds per known key).
  const size_t diff = a.size() > b.size() ? a.size() - b.size() : b.size() - a.size();
  if (diff > kEditDistanceExactUpTo) return static_cast<int>(std::min<size_t>(diff, 1 << 30));
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Override ParseOverride(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw InputError("--set " + ShortForMessage(text) +
                     ": expected dotted.key=value, found no '='");
  if (eq == 0)
    throw InputError("--set " + ShortForMessage(text) +
                     ": expected dotted.key=value, found no key");
  if (eq + 1 == text.size())
    throw InputError("--set " + ShortForMessage(text) +
                     ": expected a value after '=' (write ~ for none)");
  Override o;
  o.key = text.substr(0, eq);
  o.origin = "--set " + text;
  o.value = LoadYamlText(text.substr(eq + 1), "--set " + text);
  return o;
}

namespace {
void SetPath(YAML::Node node, const std::vector<std::string>& keys, size_t i,
             const YAML::Node& value) {
  if (i + 1 == keys.size()) {
    node[keys[i]] = value;
    return;
  }
  if (!node[keys[i]].IsMap()) node[keys[i]] = YAML::Node(YAML::NodeType::Map);
  SetPath(node[keys[i]], keys, i + 1, value);
}
}  // namespace

void ApplyOverride(YAML::Node& root, const Override& o) {
  std::vector<std::string> keys;
  std::stringstream ss(o.key);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw InputError(o.origin + ": the key has an empty part");
    keys.push_back(k);
  }
  if (!o.key.empty() && o.key.back() == '.')
    throw InputError(o.origin + ": the key has an empty part");
  if (keys.empty()) throw InputError(o.origin + ": the key is empty");
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  SetPath(root, keys, 0, YAML::Clone(o.value));
}

namespace {
// The 1-based line where a second YAML document of `text` starts (its first content line, or
// the marker line of an empty one), or 0 for one document: a line beginning with "---" after
// the first document has content, or content after a "..." end marker. Counted on the text:
// yaml-cpp's LoadAll, which would count the documents, loops forever on some malformed inputs
// (found by the config and deployment fuzzers), while Load reads only the first document.
int SecondDocumentLine(const std::string& text) {
  bool content = false, ended = false;
  int second = 0;  // the line of a second document's marker, waiting for its first content
  int line_no = 0;
  for (size_t pos = 0; pos <= text.size();) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view l(text.data() + pos, end - pos);
    ++line_no;
    pos = end + 1;
    auto marker = [&](std::string_view m) {
      return l.substr(0, 3) == m && (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
    };
    const size_t first = l.find_first_not_of(" \t\r");
    const bool blank = first == std::string_view::npos || l[first] == '#';
    if (marker("---")) {
      const size_t rest = l.find_first_not_of(" \t\r", 3);
      const bool inline_content = rest != std::string_view::npos && l[rest] != '#';
      if (second == 0 && (content || ended)) {
        if (inline_content) return line_no;
        second = line_no;
        continue;
      }
      content = content || inline_content;
      if (second == 0) content = true;
    } else if (marker("...")) {
      if (content) ended = true;
    } else if (!blank && l[0] != '%') {
      if (second != 0 || ended) return line_no;
      content = true;
    }
  }
  return second;
}
}  // namespace

YAML::Node LoadYamlText(const std::string& text, const std::string& file) {
  if (const int line = SecondDocumentLine(text))
    throw InputError(file + ":" + std::to_string(line) +
                     ": a second YAML document (after a '---' line); expected one document " +
                     "(the rest of the file would be ignored)");
  const YAML::Node root = [&] {
    try {
      return YAML::Load(text);
    } catch (const YAML::DeepRecursion& e) {
      throw InputError(file + ":" + std::to_string(e.mark.line + 1) +
                       ": not valid YAML: nested more than " + std::to_string(e.depth()) +
                       " levels deep");
    } catch (const YAML::Exception& e) {
      throw InputError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
    }
  }();
  // Anchors and aliases share nodes, so a few hundred bytes can stand for billions of nodes
  // once a reader walks the tree: walk it here, counting every node as it will be seen, and
  // refuse past a bound that a file without such repetition never reaches.
  const size_t limit = kMaxYamlNodes + text.size();
  size_t count = 0;
  std::vector<YAML::Node> stack = {root};
  while (!stack.empty()) {
    const YAML::Node n = stack.back();
    stack.pop_back();
    if (++count > limit)
      throw InputError(file + ": expands to more than " + std::to_string(limit) +
                       " YAML nodes (aliases '*name' repeating anchored '&name' parts); expected "
                       "a file whose aliases do not multiply its size");
    if (n.IsSequence()) {
      for (const auto& item : n) stack.push_back(item);
    } else if (n.IsMap()) {
      for (auto it = n.begin(); it != n.end(); ++it) {
        stack.push_back(it->first);
        stack.push_back(it->second);
      }
    }
  }
  return root;
}

YAML::Node LoadYamlFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": no such file (or not a regular file)");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > (64u << 20))
    throw InputError(path + ": " + std::to_string(size) +
                     " bytes is too large for a config (limit 64 MiB)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  if (text.find('\0') != std::string::npos)
    throw InputError(path + ": binary data (a NUL byte); expected a YAML text file");
  YAML::Node root = LoadYamlText(text, path);
  // An empty file is far more often a mistake (a failed write, the wrong path) than a request
  // for every default, which `{}` states explicitly.
  if (!root || root.IsNull())
    throw InputError(path + ": empty (no YAML content); expected a map of keys (write {} for " +
                     "every default)");
  if (!root.IsMap())
    throw InputError(path + ": expected a map of keys at the top level, found " + Describe(root));
  return root;
}

SimConfig ParseSimConfig(const YAML::Node& root, const std::string& file,
                         const std::string& base_dir, const std::vector<Override>& overrides) {
  Context ctx{file, overrides};
  SimConfig c;
  c.base_dir = base_dir;
  try {
    Reader r(root, "", ctx);
    Visit(r, c);
    r.Finish();
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": unreadable YAML value: " + e.msg);
  }
  // Cross-field errors name the --set (or scenario `set`) that gave the key, if one did.
  ValidateWithContext(&c, [&](const std::string& key) { return ctx.Where(key, YAML::Node()); });
  return c;
}

SimConfig LoadSimConfig(const std::string& path, const std::vector<Override>& overrides) {
  YAML::Node root = LoadYamlFile(path);
  for (const auto& o : overrides) ApplyOverride(root, o);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return ParseSimConfig(root, path, dir.empty() ? "." : dir, overrides);
}

void ValidateSimConfig(SimConfig* c, const std::string& file) {
  ValidateWithContext(c, [&](const std::string& key) { return file + ": " + key; });
}

namespace {
void ValidateWithContext(SimConfig* c,
                         const std::function<std::string(const std::string&)>& where) {
  auto fail = [&](const std::string& key, const std::string& what) {
    throw InputError(where(key) + ": " + what);
  };
  KinematicConfig& k = c->controller.kinematic;
  if (std::isnan(k.ramp_time_constant)) k.ramp_time_constant = ResolvedRampTimeConstant(k);

  const SimulationConfig& s = c->simulation;
  if (s.sample_time > s.duration)
    fail("simulation.sample_time", "must not exceed simulation.duration (" +
                                       FormatNumber(s.duration) + "), found " +
                                       FormatNumber(s.sample_time));
  // The continuous loop's integrator steps grow with the simulated time whatever the output
  // grid: bound it too (1e6 s is about a minute of integration, 76e6 steps at 2 us).
  if (s.duration > kMaxDuration)
    fail("simulation.duration", "must be <= " + FormatNumber(kMaxDuration) +
                                    " s, the limit on simulated time (a longer run is refused "
                                    "before it starts), found " +
                                    FormatNumber(s.duration));
  const double samples = s.duration / s.sample_time;
  if (samples > kMaxOutputSamples)
    fail("simulation.duration", "asks for " + FormatNumber(std::round(samples)) +
                                    " output samples (duration / "
                                    "sample_time); the limit is " +
                                    FormatNumber(kMaxOutputSamples) +
                                    ": shorten the run or lengthen simulation.sample_time");
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples)
    fail("simulation.duration", "must be a whole number of sample_time (" +
                                    FormatNumber(s.duration) + " / " + FormatNumber(s.sample_time) +
                                    " = " + FormatNumber(samples) + ")");
  if (s.rtol < 1e-14) fail("simulation.rtol", "must be >= 1e-14, found " + FormatNumber(s.rtol));
  // A disturbance faster than the output grid's Nyquist rate cannot show in the output, and the
  // integrator would resolve every one of its periods (a 3e6 rad/s sinusoid costs ~1e8 steps
  // over 20 s): refuse it up front.
  {
    const DisturbanceParams& dp = c->disturbance;
    const double nyquist = kPi / s.sample_time;
    auto too_fast = [&](const std::string& key, double f) {
      if (std::abs(f) > nyquist)
        fail(key, "must be at most pi / simulation.sample_time = " + FormatNumber(nyquist) +
                      " rad/s (the fastest oscillation the output grid resolves), found " +
                      FormatNumber(f) + "; shorten simulation.sample_time to simulate it");
    };
    if (dp.type == DisturbanceParams::Type::kSinusoid)
      for (int i = 0; i < 2; ++i)
        too_fast("disturbance.frequency[" + std::to_string(i) + "]",
                 dp.frequency[static_cast<size_t>(i)]);
    if (dp.type == DisturbanceParams::Type::kNoise) too_fast("disturbance.bandwidth", dp.bandwidth);
  }
  if (s.mode == SimulationConfig::Mode::kContinuous) {
    if (s.reference_derivative == SimulationConfig::ReferenceDerivative::kBackwardDifference)
      fail("simulation.reference_derivative",
           "backward_difference needs simulation.mode: sampled (the continuous loop is analytic)");
    if (c->estimation.enabled)
      fail("estimation", "filters run on samples: set simulation.mode: sampled");
  }

  const ReferenceConfig& r = c->reference;
  switch (r.type) {
    case ReferenceConfig::Type::kLine:
      if (std::hypot(r.velocity[0], r.velocity[1]) < 1e-9)
        fail("reference.velocity",
             "must be nonzero (the heading of a standing reference is undefined)");
      break;
    case ReferenceConfig::Type::kCircle:
      if (std::abs(r.angular_rate) < 1e-12)
        fail("reference.angular_rate", "must be nonzero (the circle would stand still)");
      break;
    case ReferenceConfig::Type::kFigureEight:
      if (std::abs(r.angular_rate) < 1e-12)
        fail("reference.angular_rate", "must be nonzero (the figure eight would stand still)");
      if (std::abs(r.size[0]) < 1e-12)
        fail("reference.size", "the x amplitude must be nonzero (the speed would vanish)");
      break;
    case ReferenceConfig::Type::kWaypoints:
      if (r.points.size() < 2)
        fail("reference.points",
             "expected at least two points, found " + std::to_string(r.points.size()));
      for (size_t i = 1; i < r.points.size(); ++i)
        if (std::hypot(r.points[i][0] - r.points[i - 1][0], r.points[i][1] - r.points[i - 1][1]) <
            1e-9)
          fail("reference.points[" + std::to_string(i) + "]", "repeats the point before it");
      break;
    case ReferenceConfig::Type::kCsv:
      if (r.file.empty()) fail("reference.file", "expected the path of a CSV with columns t,x,y");
      break;
    case ReferenceConfig::Type::kStepPath:
      break;
  }

  auto check_cov = [&](const Covariance& m, int dim, const std::string& key) {
    if (m.size() == 0) return;
    if (m.rows() != dim || m.cols() != dim)
      fail(key, "expected " + std::to_string(dim) + " entries");
  };
  check_cov(c->noise.velocity.process_cov, 2, "noise.velocity.process_cov");
  check_cov(c->noise.velocity.meas_cov, 2, "noise.velocity.meas_cov");
  check_cov(c->noise.pose.process_cov, 3, "noise.pose.process_cov");
  check_cov(c->noise.pose.meas_cov, 3, "noise.pose.meas_cov");
  // The filters' type-dependent defaults, written into the config so that config.resolved.yaml
  // and the exports state them.
  for (FilterConfig* f : {&c->estimation.velocity_filter, &c->estimation.pose_filter}) {
    using T = FilterConfig::Type;
    const bool sliding =
        f->type == T::kSif || f->type == T::kEsif || f->type == T::kAsif || f->type == T::kAesif;
    if (sliding) f->switch_c = ResolvedSwitchC(*f);
    if (f->type == T::kAsif || f->type == T::kAesif) f->post_switch_c = ResolvedPostSwitchC(*f);
  }
  const auto& vf = c->estimation.velocity_filter;
  const auto& pf = c->estimation.pose_filter;
  if (!vf.fixed_boundary.empty() && vf.fixed_boundary.size() != 2)
    fail("estimation.velocity_filter.fixed_boundary",
         "expected 2 entries (v, omega), found " + std::to_string(vf.fixed_boundary.size()));
  if (!pf.fixed_boundary.empty() && pf.fixed_boundary.size() != 3)
    fail("estimation.pose_filter.fixed_boundary",
         "expected 3 entries (x, y, theta), found " + std::to_string(pf.fixed_boundary.size()));
  if (c->disturbance.type == DisturbanceParams::Type::kStep &&
      !(c->disturbance.until > c->disturbance.at))
    fail("disturbance.until", "must be after disturbance.at (" + FormatNumber(c->disturbance.at) +
                                  " s), found " + FormatNumber(c->disturbance.until));
  for (size_t i = 0; i < c->faults.size(); ++i) {
    const FaultConfig& f = c->faults[i];
    const std::string key = "faults[" + std::to_string(i) + "]";
    const size_t dim = f.model == FaultConfig::Model::kPose ? 3 : 2;
    const std::string what = dim == 3 ? "pose (x, y, theta)" : "velocity (v, omega)";
    if (!(f.until > f.at))
      fail(key + ".until",
           "must be after at (" + FormatNumber(f.at) + " s), found " + FormatNumber(f.until));
    auto check_dim = [&](const char* name, const std::vector<double>& x, const char* noun) {
      if (x.size() != dim)
        fail(key + "." + name, "expected " + std::to_string(dim) + " " + noun + " for the " + what +
                                   (f.on_measurement() ? " measurement" : " model") + ", found " +
                                   std::to_string(x.size()));
    };
    switch (f.kind) {
      case FaultConfig::Kind::kStateScale:
      case FaultConfig::Kind::kIncrementScale:
        check_dim("factors", f.factors, "factors");
        break;
      case FaultConfig::Kind::kMeasurementBias:
        check_dim("bias", f.bias, "values");
        break;
      case FaultConfig::Kind::kOutliers:
        check_dim("size", f.size, "sizes");
        break;
      case FaultConfig::Kind::kDropout:
        // Within the 1e-9 dt rounding slack of a sample time, t = 0 counts as in the window.
        if (!(f.at > 1e-6 * s.sample_time))
          fail(key + ".at",
               "a dropout must start after t = 0 (the controller's first step "
               "needs both measurements), found " +
                   FormatNumber(f.at));
        break;
      case FaultConfig::Kind::kStuck:
        break;
    }
    // Only the sampled loop with estimation measures anything (the continuous loop and a
    // sampled loop without an estimation block hand the controller the true state).
    if (f.on_measurement() &&
        (s.mode != SimulationConfig::Mode::kSampled || !c->estimation.enabled))
      fail(key + ".kind",
           "a measurement fault needs measurements: simulation.mode: sampled and an "
           "estimation block (noise and filters; a filter of type none passes the measurement "
           "through)");
  }
}

}  // namespace

YAML::Node SimConfigToNode(const SimConfig& config) { return YAML::Load(SimConfigToYaml(config)); }

std::string SimConfigToYaml(const SimConfig& config) {
  SimConfig c = config;
  YAML::Emitter out;
  out << YAML::BeginMap;
  Writer w(out);
  Visit(w, c);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace biotrack
