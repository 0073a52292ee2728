#include "biotrack/deploy/export.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include "biotrack/config/config_io.h"
#include "biotrack/config/internal/yaml_text.h"
#include "biotrack/config/provenance.h"
#include "biotrack/core/error.h"
#include "biotrack/core/number.h"
#include "biotrack/core/version.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/internal/json_fields.h"
#include "biotrack/runtime/parameter_table.h"

namespace biotrack {

using Type = ParamValue::Type;

const ParamValue* ParamValue::Find(const std::string& key) const {
  for (const Entry& e : children)
    if (e.key == key) return &e.value;
  return nullptr;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Scalars

// FormatNumber with a float look for every reader: YAML 1.1 (PyYAML, used by ros2 param load)
// reads "1e-08" as a string, so the mantissa always gets a dot ("1.0e-08"). Round-trips.
std::string FloatText(double x) {
  std::string s = FormatNumber(x);
  const auto e = s.find_first_of("eE");
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

bool ParseInteger(const std::string& s, std::int64_t* out) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [ptr, ec] = std::from_chars(b, e, *out);
  return ec == std::errc() && ptr == e;
}

ParamValue Scalar(Type t) {
  ParamValue v;
  v.type = t;
  return v;
}
ParamValue Double(double x) {
  ParamValue v = Scalar(Type::kDouble);
  v.d = x;
  return v;
}
ParamValue String(std::string s) {
  ParamValue v = Scalar(Type::kString);
  v.s = std::move(s);
  return v;
}
ParamValue Group() { return Scalar(Type::kGroup); }
void Add(ParamValue* group, std::string key, ParamValue value) {
  group->children.push_back({std::move(key), std::move(value)});
}

// A plain (unquoted) scalar typed as rcl types it: bool, integer, float, else string.
ParamValue TypedScalar(const std::string& text, bool quoted) {
  if (!quoted) {
    if (text == "true" || text == "True" || text == "TRUE" || text == "false" || text == "False" ||
        text == "FALSE") {
      ParamValue v = Scalar(Type::kBool);
      v.b = text[0] == 't' || text[0] == 'T';
      return v;
    }
    std::int64_t i;
    if (ParseInteger(text, &i)) {
      ParamValue v = Scalar(Type::kInteger);
      v.i = i;
      return v;
    }
    double d;
    if (ParseNumber(text, &d)) return Double(d);
  }
  return String(text);
}

// A list of scalars of one type (integers and floats mixed become floats); false if the items
// are not such a list.
bool MakeList(const std::vector<ParamValue>& items, ParamValue* out) {
  if (items.empty()) return false;
  bool all_numbers = true;
  Type t = items[0].type;
  bool same = true;
  for (const ParamValue& v : items) {
    if (v.type == Type::kGroup || static_cast<int>(v.type) > static_cast<int>(Type::kString))
      return false;
    same = same && v.type == t;
    all_numbers = all_numbers && (v.type == Type::kInteger || v.type == Type::kDouble);
  }
  if (!same && !all_numbers) return false;
  if (!same) t = Type::kDouble;
  switch (t) {
    case Type::kBool:
      *out = Scalar(Type::kBoolList);
      for (const auto& v : items) out->bools.push_back(v.b);
      return true;
    case Type::kInteger:
      *out = Scalar(Type::kIntegerList);
      for (const auto& v : items) out->integers.push_back(v.i);
      return true;
    case Type::kDouble:
      *out = Scalar(Type::kDoubleList);
      for (const auto& v : items)
        out->doubles.push_back(v.type == Type::kInteger ? static_cast<double>(v.i) : v.d);
      return true;
    case Type::kString:
      *out = Scalar(Type::kStringList);
      for (const auto& v : items) out->strings.push_back(v.s);
      return true;
    default:
      return false;
  }
}

std::string FlowYaml(const YAML::Node& n) {
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

// A scalar that YAML (and a ROS 2 node's parameter loader) takes as text whatever it reads:
// quoted ("1.0", '1.0', tag "!") or tagged as a string (!!str 1.0). A plain scalar, or one tagged
// as a number or bool, is typed by its text.
bool NotPlain(const YAML::Node& n) {
  const std::string& tag = n.Tag();
  return tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int" &&
         tag != "tag:yaml.org,2002:bool";
}

// A map key as a name: a key that is itself a list or a map (YAML allows it) is named by its
// YAML text.
std::string KeyText(const YAML::Node& key) { return key.IsScalar() ? key.Scalar() : FlowYaml(key); }

// Groups nested deeper than this under a tree given to FromYaml (the provenance of a tuned
// config) are kept as their YAML text, so that what export writes stays within the depth its
// readers take (kMaxDepth below, counted from `parameters`, the provenance sitting 2 down).
constexpr int kMaxYamlGroupDepth = 16;

// A YAML subtree as parameters. What rcl cannot hold (lists of maps, nested or mixed lists,
// empty lists, nulls) is kept as its YAML text in a string.
ParamValue FromYaml(const YAML::Node& n, int depth = 0) {
  if (n.IsMap() && depth >= kMaxYamlGroupDepth) return String(FlowYaml(n));
  if (n.IsMap()) {
    ParamValue g = Group();
    for (auto it = n.begin(); it != n.end(); ++it)
      Add(&g, KeyText(it->first), FromYaml(it->second, depth + 1));
    return g;
  }
  if (n.IsScalar()) return TypedScalar(n.Scalar(), NotPlain(n));
  if (n.IsSequence()) {
    std::vector<ParamValue> items;
    bool scalars = true;
    for (const auto& item : n) {
      if (!item.IsScalar()) {
        scalars = false;
        break;
      }
      items.push_back(TypedScalar(item.Scalar(), NotPlain(item)));
    }
    ParamValue list;
    if (scalars && MakeList(items, &list)) return list;
  }
  return String(n.IsNull() ? "" : FlowYaml(n));
}

// ---------------------------------------------------------------------------------------------
// ROS 2 YAML

void EmitRos(YAML::Emitter& out, const ParamValue& v) {
  auto emit_string = [&](const std::string& s) { out << YAML::DoubleQuoted << s; };
  switch (v.type) {
    case Type::kBool:
      out << (v.b ? "true" : "false");
      break;
    case Type::kInteger:
      out << std::to_string(v.i);
      break;
    case Type::kDouble:
      out << FloatText(v.d);
      break;
    case Type::kString:
      emit_string(v.s);
      break;
    case Type::kBoolList:
      out << YAML::Flow << YAML::BeginSeq;
      for (bool b : v.bools) out << (b ? "true" : "false");
      out << YAML::EndSeq;
      break;
    case Type::kIntegerList:
      out << YAML::Flow << YAML::BeginSeq;
      for (auto i : v.integers) out << std::to_string(i);
      out << YAML::EndSeq;
      break;
    case Type::kDoubleList:
      out << YAML::Flow << YAML::BeginSeq;
      for (double d : v.doubles) out << FloatText(d);
      out << YAML::EndSeq;
      break;
    case Type::kStringList:
      out << YAML::Flow << YAML::BeginSeq;
      for (const auto& s : v.strings) emit_string(s);
      out << YAML::EndSeq;
      break;
    case Type::kGroup:
      out << YAML::BeginMap;
      for (const auto& e : v.children) {
        out << YAML::Key << e.key << YAML::Value;
        EmitRos(out, e.value);
      }
      out << YAML::EndMap;
      break;
  }
}

std::string Header(const ExportOptions& o, const char* prefix) {
  std::string h;
  h += std::string(prefix) + " biotrack deployment parameters, written by biotrack " + kVersion +
       " (" + kGitRevision + ")";
  if (!o.source.empty()) h += std::string("\n") + prefix + " from " + o.source;
  h += std::string("\n") + prefix +
       " Check with: biotrack export --check FILE --disturbance-bound dv,dw\n";
  return h;
}

// The node layout the file is for (README, "Deploying on a robot").
constexpr const char* kRos2Layout =
    "# One parameter set for the runtime's two stages (libbiotrack_runtime):\n"
    "#   kinematic stage (e.g. inside a Nav2 controller plugin you write; pose, velocity ->\n"
    "#     v_r, omega_r as a Twist): controller.kinematic, controller.measurement_range,\n"
    "#     reference, reference_derivative, estimation.pose_filter, initial_state, sample_time\n"
    "#   dynamic stage (e.g. a ros2_control effort controller's update(); v_r, omega_r, their\n"
    "#     rates, measured v, omega -> wheel torques): robot, controller.dynamic,\n"
    "#     controller.measurement_range, estimation.velocity_filter, initial_state, sample_time\n"
    "# Both can load this whole file: biotrack_controller_create(FILE) reads it as it is.\n";

std::string WriteRos2(const ParamValue& params, const ExportOptions& o) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  if (!o.ros_namespace.empty())
    out << YAML::Key << o.ros_namespace << YAML::Value << YAML::BeginMap;
  out << YAML::Key << o.node << YAML::Value << YAML::BeginMap << YAML::Key << "ros__parameters"
      << YAML::Value;
  EmitRos(out, params);
  out << YAML::EndMap;
  if (!o.ros_namespace.empty()) out << YAML::EndMap;
  out << YAML::EndMap;
  return Header(o, "#") + kRos2Layout + out.c_str() + "\n";
}

// ---------------------------------------------------------------------------------------------
// JSON (the only non-finite value a deployment file holds is torque_limit's "none": null)

nlohmann::json ToJson(const ParamValue& v) {
  using nlohmann::json;
  switch (v.type) {
    case Type::kBool:
      return v.b;
    case Type::kInteger:
      return v.i;
    case Type::kDouble:
      return FiniteOrNull(v.d);
    case Type::kString:
      return v.s;
    case Type::kBoolList: {
      json a = json::array();
      for (bool b : v.bools) a.push_back(b);
      return a;
    }
    case Type::kIntegerList:
      return v.integers;
    case Type::kDoubleList: {
      json a = json::array();
      for (double d : v.doubles) a.push_back(FiniteOrNull(d));
      return a;
    }
    case Type::kStringList:
      return v.strings;
    case Type::kGroup: {
      json o = json::object();
      for (const auto& e : v.children) o[e.key] = ToJson(e.value);
      return o;
    }
  }
  return nullptr;
}

std::string WriteJson(const ParamValue& params, const ExportOptions& o) {
  nlohmann::ordered_json j;
  j["biotrack_deployment"] = 1;
  j["node"] = o.node;
  j["namespace"] = o.ros_namespace;
  // nlohmann::json sorts keys; the ordered variant keeps the tree's order.
  std::function<nlohmann::ordered_json(const ParamValue&)> ordered =
      [&](const ParamValue& v) -> nlohmann::ordered_json {
    if (v.type != Type::kGroup) return nlohmann::ordered_json::parse(ToJson(v).dump());
    nlohmann::ordered_json obj = nlohmann::ordered_json::object();
    for (const auto& e : v.children) obj[e.key] = ordered(e.value);
    return obj;
  };
  j["parameters"] = ordered(params);
  return j.dump(2) + "\n";
}

// ---------------------------------------------------------------------------------------------
// C++ header

const std::set<std::string>& CppKeywords() {
  static const std::set<std::string> k = {
      "alignas",  "alignof",  "and",      "asm",      "auto",     "bool",      "break",
      "case",     "catch",    "char",     "class",    "const",    "constexpr", "continue",
      "default",  "delete",   "do",       "double",   "else",     "enum",      "explicit",
      "export",   "extern",   "false",    "float",    "for",      "friend",    "goto",
      "if",       "inline",   "int",      "long",     "mutable",  "namespace", "new",
      "noexcept", "not",      "nullptr",  "operator", "or",       "private",   "protected",
      "public",   "register", "return",   "short",    "signed",   "sizeof",    "static",
      "struct",   "switch",   "template", "this",     "throw",    "true",      "try",
      "typedef",  "typeid",   "typename", "union",    "unsigned", "using",     "virtual",
      "void",     "volatile", "while",    "xor"};
  return k;
}

std::string Identifier(const std::string& key) {
  std::string s;
  for (char c : key) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) s = "_" + s;
  if (CppKeywords().count(s)) s += "_";
  return s;
}

std::string CppString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string CppDouble(double x) {
  if (std::isnan(x)) return "std::numeric_limits<double>::quiet_NaN()";
  if (std::isinf(x))
    return x > 0 ? "std::numeric_limits<double>::infinity()"
                 : "-std::numeric_limits<double>::infinity()";
  return FloatText(x);
}

// Units and meanings of the exported keys, for the header's comments: the deployed parameters'
// from their one table (runtime/parameter_table.h), the laws' and filters' from here.
std::string UnitOf(const std::string& path) {
  if (const runtime::ParameterInfo* p = runtime::FindParameter(path)) return runtime::Describe(*p);
  static const std::map<std::string, std::string> units = {
      {"controller.kinematic.law", "bioinspired | backstepping"},
      {"controller.kinematic.neuron2_input", "e3 | e2"},
      {"controller.dynamic.law", "bioinspired_smc | smc"},
  };
  if (auto it = units.find(path); it != units.end()) return it->second;
  const auto dot = path.rfind('.');
  const std::string leaf = dot == std::string::npos ? path : path.substr(dot + 1);
  if (path.rfind("estimation.velocity_filter.", 0) == 0 &&
      (leaf == "process_cov" || leaf == "meas_cov"))
    return "(v, omega) [m^2/s^2, rad^2/s^2]; diagonal, or row-major 2x2";
  if (path.rfind("estimation.pose_filter.", 0) == 0 &&
      (leaf == "process_cov" || leaf == "meas_cov"))
    return "(x, y, theta) [m^2, m^2, rad^2]; diagonal, or row-major 3x3";
  return "";
}

std::string GroupTypeName(const std::string& key) {
  std::string s = Identifier(key);
  std::string out;
  bool up = true;
  for (char c : s) {
    if (c == '_') {
      up = true;
      continue;
    }
    out += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
    up = false;
  }
  return (out.empty() ? "Unnamed" : out) + "Group";
}

void EmitCpp(std::string* out, const ParamValue& g, const std::string& path, int depth) {
  const std::string ind(2 * depth, ' ');
  for (const auto& e : g.children) {
    const std::string name = Identifier(e.key);
    const std::string p = path.empty() ? e.key : path + "." + e.key;
    const ParamValue& v = e.value;
    std::string line;
    auto list = [&](const char* type, size_t n, const std::vector<std::string>& items) {
      line = ind + "std::array<" + type + ", " + std::to_string(n) + "> " + name + "{{";
      for (size_t i = 0; i < items.size(); ++i) line += (i ? ", " : "") + items[i];
      line += "}};";
    };
    std::vector<std::string> items;
    switch (v.type) {
      case Type::kGroup:
        *out += ind + "struct " + GroupTypeName(e.key) + " {\n";
        EmitCpp(out, v, p, depth + 1);
        *out += ind + "} " + name + ";\n";
        continue;
      case Type::kBool:
        line = ind + "bool " + name + " = " + (v.b ? "true" : "false") + ";";
        break;
      case Type::kInteger:
        line = ind + "std::int64_t " + name + " = " + std::to_string(v.i) + ";";
        break;
      case Type::kDouble:
        line = ind + "double " + name + " = " + CppDouble(v.d) + ";";
        break;
      case Type::kString:
        line = ind + "const char* " + name + " = " + CppString(v.s) + ";";
        break;
      case Type::kBoolList:
        for (bool b : v.bools) items.push_back(b ? "true" : "false");
        list("bool", items.size(), items);
        break;
      case Type::kIntegerList:
        for (auto i : v.integers) items.push_back(std::to_string(i));
        list("std::int64_t", items.size(), items);
        break;
      case Type::kDoubleList:
        for (double d : v.doubles) items.push_back(CppDouble(d));
        list("double", items.size(), items);
        break;
      case Type::kStringList:
        for (const auto& s : v.strings) items.push_back(CppString(s));
        list("const char*", items.size(), items);
        break;
    }
    const std::string unit = UnitOf(p);
    if (!unit.empty()) line += "  // " + unit;
    *out += line + "\n";
  }
}

std::string WriteHeader(const ParamValue& params, const ExportOptions& o) {
  std::string out = Header(o, "//");
  out += "// node: " + o.node + (o.ros_namespace.empty() ? "" : ", namespace: " + o.ros_namespace) +
         "\n";
  out += "#pragma once\n\n#include <array>\n#include <cstdint>\n#include <limits>\n\n";
  out += "namespace " + Identifier(o.node) + " {\n\n";
  out += "struct Parameters {\n";
  EmitCpp(&out, params, "", 1);
  out += "};\n\n";
  out += "inline constexpr Parameters kParameters{};\n\n";
  out += "}  // namespace " + Identifier(o.node) + "\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Reading back

[[noreturn]] void Fail(const std::string& file, int line, const std::string& what) {
  throw InputError(file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
}

// yaml-cpp keeps both entries of a repeated key and a lookup sees one of them: refuse it, as a
// config does (every map of the file, at any depth).
void RefuseDuplicateKeys(const YAML::Node& n, const std::string& file, const std::string& path,
                         int depth = 0) {
  if (depth > 64) return;  // deeper than any deployment file; LoadYamlText bounds the size
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = KeyText(it->first);
      if (!seen.insert(key).second)
        Fail(file, it->first.Mark().is_null() ? 0 : it->first.Mark().line + 1,
             path + key + ": given twice in the same map; expected each key once");
      RefuseDuplicateKeys(it->second, file, path + key + ".", depth + 1);
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i)
      RefuseDuplicateKeys(n[i], file, path + "[" + std::to_string(i) + "].", depth + 1);
  }
}

DeploymentFile ParseRos2(const std::string& text, const std::string& file) {
  const YAML::Node root = LoadYamlText(text, file);
  RefuseDuplicateKeys(root, file, "");
  if (!root.IsMap())
    Fail(file, 0, "expected a ROS 2 parameter file (NODE: ros__parameters: ...), found no map");
  DeploymentFile d;
  d.format = ExportFormat::kRos2;
  // Every NODE: ros__parameters: at the top or one namespace down. A file with several nodes
  // (a whole Nav2 parameter file) is searched for the one that holds a biotrack controller:
  // `controller` directly, or a Nav2 plugin block of biotrack's type; else the first node.
  // Read through const nodes only: yaml-cpp's non-const operator[] inserts missing keys.
  struct Candidate {
    std::string ns, node;
    YAML::Node params;
  };
  std::vector<Candidate> candidates;
  const YAML::Node& croot = root;
  auto collect = [&](const YAML::Node& level, const std::string& ns) {
    for (auto it = level.begin(); it != level.end(); ++it) {
      const YAML::Node value = it->second;
      if (!value.IsMap()) continue;
      const YAML::Node p = value["ros__parameters"];
      if (p && p.IsMap()) candidates.push_back({ns, KeyText(it->first), p});
    }
  };
  collect(croot, "");
  for (auto it = croot.begin(); it != croot.end(); ++it)
    if (it->second.IsMap()) collect(it->second, KeyText(it->first));
  if (candidates.empty())
    Fail(file, 0,
         std::string("expected NODE: ros__parameters: (optionally under a namespace), found no "
                     "ros__parameters map") +
             (croot["controller"] ? " (this looks like a simulation config: export it first, "
                                    "or use biotrack verify)"
                                  : ""));
  auto holds_biotrack = [](const YAML::Node& p) {
    if (p["controller"]) return true;
    for (auto it = p.begin(); it != p.end(); ++it) {
      const YAML::Node v = it->second;
      if (v.IsMap() && v["plugin"] && v["plugin"].IsScalar() &&
          v["plugin"].Scalar() == kNav2PluginType)
        return true;
    }
    return false;
  };
  // One node only may be the one checked: with two biotrack nodes (or several nodes and none
  // recognisably biotrack's) a check of one would pass the file whatever the other holds.
  auto node_name = [](const Candidate& c) { return (c.ns.empty() ? "" : c.ns + "/") + c.node; };
  std::vector<const Candidate*> biotrack_nodes;
  for (const auto& c : candidates)
    if (holds_biotrack(c.params)) biotrack_nodes.push_back(&c);
  if (biotrack_nodes.size() > 1)
    Fail(file, 0,
         "nodes " + node_name(*biotrack_nodes[0]) + " and " + node_name(*biotrack_nodes[1]) +
             " both carry biotrack parameters; expected one node per deployment file (check "
             "each in a file of its own)");
  if (biotrack_nodes.empty() && candidates.size() > 1)
    Fail(file, 0,
         std::to_string(candidates.size()) + " nodes (" + node_name(candidates[0]) + ", " +
             node_name(candidates[1]) + (candidates.size() > 2 ? ", ..." : "") +
             ") and none carries biotrack parameters (a controller block, or a Nav2 plugin of "
             "type " +
             kNav2PluginType + "); expected the node to check");
  const Candidate* chosen = biotrack_nodes.empty() ? &candidates.front() : biotrack_nodes[0];
  d.node = chosen->node;
  d.ros_namespace = chosen->ns;
  const YAML::Node params = chosen->params;
  ParamValue tree = FromYaml(params);
  if (const ParamValue* plugins = tree.Find("controller_plugins")) {
    // A Nav2 controller_server: the gains sit in the block of the plugin of biotrack's type
    // (else the first plugin named in controller_plugins).
    d.nav2 = true;
    const std::string where = d.node + ".ros__parameters.";
    if (plugins->type != Type::kStringList || plugins->strings.empty())
      Fail(file, 0, where + "controller_plugins: expected a list of plugin names");
    const ParamValue* plugin = nullptr;
    for (const auto& name : plugins->strings) {
      const ParamValue* p = tree.Find(name);
      const ParamValue* type = p ? p->Find("plugin") : nullptr;
      if (type && type->type == Type::kString && type->s == kNav2PluginType) {
        plugin = p;
        break;
      }
    }
    if (!plugin) plugin = tree.Find(plugins->strings[0]);
    if (!plugin || plugin->type != Type::kGroup)
      Fail(file, 0,
           where + plugins->strings[0] +
               ": expected the plugin's parameter block named in controller_plugins");
    d.parameters = *plugin;
    auto& ch = d.parameters.children;
    ch.erase(std::remove_if(ch.begin(), ch.end(), [](const auto& e) { return e.key == "plugin"; }),
             ch.end());
  } else {
    d.parameters = tree;
  }
  return d;
}

// Deeper than any tree biotrack writes (4 levels under `parameters`), shallow enough that the
// recursion below cannot exhaust the stack on a crafted file.
constexpr int kMaxDepth = 32;

ParamValue FromJson(const nlohmann::json& j, const std::string& file, int depth = 0) {
  if (depth > kMaxDepth)
    Fail(file, 0,
         "nested more than " + std::to_string(kMaxDepth) + " levels; expected the " +
             "parameter tree of a biotrack deployment");
  if (j.is_object()) {
    ParamValue g = Group();
    for (auto it = j.begin(); it != j.end(); ++it)
      Add(&g, it.key(), FromJson(it.value(), file, depth + 1));
    return g;
  }
  if (j.is_null()) return Double(kInf);  // the writer's "no limit" (torque_limit)
  if (j.is_boolean()) {
    ParamValue v = Scalar(Type::kBool);
    v.b = j.get<bool>();
    return v;
  }
  if (j.is_number_integer()) {
    ParamValue v = Scalar(Type::kInteger);
    v.i = j.get<std::int64_t>();
    return v;
  }
  if (j.is_number()) return Double(j.get<double>());
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    double d;
    if ((s == ".inf" || s == "-.inf" || s == ".nan") && ParseNumber(s, &d)) return Double(d);
    return String(s);
  }
  // A list of numbers straight into its list (a ParamValue per item cost about 200 bytes each:
  // 40 MB for 100 000 waypoints), with MakeList's types: integers, or doubles when any is one.
  const auto is_number = [](const nlohmann::json& x) { return x.is_number(); };
  if (j.is_array() && !j.empty() && std::all_of(j.begin(), j.end(), is_number)) {
    const bool integers = std::all_of(
        j.begin(), j.end(), [](const nlohmann::json& x) { return x.is_number_integer(); });
    ParamValue list = Scalar(integers ? Type::kIntegerList : Type::kDoubleList);
    for (const auto& x : j)
      if (integers)
        list.integers.push_back(x.get<std::int64_t>());
      else
        list.doubles.push_back(x.is_number_integer() ? static_cast<double>(x.get<std::int64_t>())
                                                     : x.get<double>());
    return list;
  }
  if (j.is_array()) {
    std::vector<ParamValue> items;
    for (const auto& item : j) items.push_back(FromJson(item, file, depth + 1));
    ParamValue list;
    if (MakeList(items, &list)) return list;
  }
  return String(j.dump());
}

DeploymentFile ParseJsonDeployment(const std::string& text, const std::string& file) {
  const nlohmann::json j = ParseJsonFile(text, file);
  if (!j.is_object() || !j.contains("parameters") || !j["parameters"].is_object())
    Fail(file, 0, "expected a biotrack deployment JSON with a \"parameters\" object");
  // The top level is export's: its format version (1), node, namespace and parameters.
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "biotrack_deployment" && it.key() != "node" && it.key() != "namespace" &&
        it.key() != "parameters")
      Fail(file, 0,
           it.key() +
               ": unknown top-level key; a deployment JSON has biotrack_deployment, node, "
               "namespace and parameters");
  const nlohmann::json& version =
      j.contains("biotrack_deployment") ? j["biotrack_deployment"] : nlohmann::json();
  if (!version.is_number_integer() || version.get<long long>() != 1)
    Fail(file, 0,
         "biotrack_deployment: expected 1 (the format this biotrack reads), found " +
             (version.is_null() ? std::string("nothing") : version.dump()));
  for (const char* key : {"node", "namespace"})
    if (j.contains(key) && !j[key].is_string())
      Fail(file, 0, std::string(key) + ": expected a string, found " + j[key].dump());
  DeploymentFile d;
  d.format = ExportFormat::kJson;
  if (j.contains("node")) d.node = j["node"];
  if (j.contains("namespace")) d.ros_namespace = j["namespace"];
  d.parameters = FromJson(j["parameters"], file);
  return d;
}

// Splits "a, "b, c", d" at top-level commas, respecting quoted strings.
std::vector<std::string> SplitItems(const std::string& s) {
  std::vector<std::string> items;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted && c == '\\' && i + 1 < s.size()) {
      cur += c;
      cur += s[++i];
      continue;
    }
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) {
      items.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  if (!cur.empty() || !items.empty()) items.push_back(cur);
  for (auto& item : items) {
    const auto b = item.find_first_not_of(' ');
    const auto e = item.find_last_not_of(' ');
    item = b == std::string::npos ? "" : item.substr(b, e - b + 1);
  }
  return items;
}

ParamValue HeaderValue(const std::string& type, const std::string& text, const std::string& file,
                       int line) {
  auto bad = [&]() -> ParamValue {
    Fail(file, line, "expected a " + type + " value, found '" + text + "'");
  };
  if (type == "bool") {
    if (text != "true" && text != "false") bad();
    ParamValue v = Scalar(Type::kBool);
    v.b = text == "true";
    return v;
  }
  if (type == "std::int64_t") {
    ParamValue v = Scalar(Type::kInteger);
    if (!ParseInteger(text, &v.i)) bad();
    return v;
  }
  if (type == "double") {
    if (text == "std::numeric_limits<double>::infinity()") return Double(kInf);
    if (text == "-std::numeric_limits<double>::infinity()") return Double(-kInf);
    if (text == "std::numeric_limits<double>::quiet_NaN()") return Double(NAN);
    double d;
    if (!ParseNumber(text, &d)) bad();
    return Double(d);
  }
  // const char*
  if (text.size() < 2 || text.front() != '"' || text.back() != '"') bad();
  std::string s;
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    if (text[i] == '\\' && i + 2 < text.size()) {
      const char n = text[++i];
      s += n == 'n' ? '\n' : n == 't' ? '\t' : n;
    } else {
      s += text[i];
    }
  }
  return String(s);
}

DeploymentFile ParseHeader(const std::string& text, const std::string& file) {
  static const std::regex open(R"(^\s*struct (\w+) \{\s*$)");
  static const std::regex close(R"(^\s*\} (\w+);.*$)");
  static const std::regex scalar(
      R"(^\s*(double|bool|std::int64_t|const char\*) (\w+) = (.*);(\s*//.*)?$)");
  static const std::regex list(
      R"(^\s*std::array<(double|bool|std::int64_t|const char\*), (\d+)> (\w+)\{\{(.*)\}\};(\s*//.*)?$)");
  static const std::regex node_line(R"(^// node: ([^,]*)(, namespace: (.*))?$)");
  DeploymentFile d;
  d.format = ExportFormat::kHeader;
  std::vector<ParamValue> stack;
  std::vector<std::set<std::string>> names;  // per open struct: a field given twice is refused
  bool done = false;
  std::istringstream in(text);
  std::string l;
  int line = 0;
  std::smatch m;
  auto add = [&](const std::string& name, ParamValue v) {
    if (!names.back().insert(name).second)
      Fail(file, line, name + ": given twice in the same struct; expected each field once");
    Add(&stack.back(), name, std::move(v));
  };
  auto add_list = [&](const std::string& type, const std::string& count, const std::string& name,
                      const std::string& items_text) {
    const std::vector<std::string> texts = SplitItems(items_text);
    size_t n = 0;
    const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
    if (ec != std::errc() || end != count.data() + count.size() || texts.size() != n)
      Fail(file, line,
           "std::array of " + count + " holds " + std::to_string(texts.size()) + " values");
    ParamValue v;
    if (texts.empty()) Fail(file, line, "expected a list of one type");  // as MakeList refuses
    if (type == "double") {  // straight into the list (no ParamValue kept per item)
      v = Scalar(Type::kDoubleList);
      for (const auto& item : texts) v.doubles.push_back(HeaderValue(type, item, file, line).d);
    } else {
      std::vector<ParamValue> items;
      for (const auto& item : texts) items.push_back(HeaderValue(type, item, file, line));
      if (!MakeList(items, &v)) Fail(file, line, "expected a list of one type");
    }
    add(name, v);
  };
  while (std::getline(in, l)) {
    ++line;
    // libstdc++'s regex recurses per character: a long line (the waypoints of a long path) is
    // read as a std::array<double, N> whose head (up to "{{") and tail (after "}};") are
    // matched apart and whose items are split; any other long line is refused.
    if (l.size() > 20000) {
      if (done) continue;
      static const std::regex tail(R"(\s*(//.*)?)");
      const size_t from = l.find("{{"), to = l.rfind("}};");
      std::smatch h;
      const std::string head =
          from != std::string::npos && from < 200 ? l.substr(0, from + 2) + "}};" : "";
      if (stack.empty() || to == std::string::npos || to < from || l.size() - to > 1000 ||
          !std::regex_match(head, h, list) || h[1] != "double" ||
          !std::regex_match(l.substr(to + 3), tail))
        Fail(file, line,
             "a line of " + std::to_string(l.size()) +
                 " characters; expected a field (a header holds a line this long only as a "
                 "std::array<double, N>: export a long text or list as json or ros2)");
      add_list(h[1], h[2], h[3], l.substr(from + 2, to - from - 2));
      continue;
    }
    if (std::regex_match(l, m, node_line)) {
      d.node = m[1];
      d.ros_namespace = m[3];
      continue;
    }
    if (done) continue;
    if (std::regex_match(l, m, open)) {
      if (stack.size() > static_cast<size_t>(kMaxDepth))
        Fail(file, line, "structs nested more than " + std::to_string(kMaxDepth) + " levels");
      stack.push_back(Group());
      names.emplace_back();
      continue;
    }
    if (stack.empty()) continue;
    if (stack.size() == 1 && l == "};") {
      d.parameters = stack.back();
      done = true;
      continue;
    }
    if (std::regex_match(l, m, close)) {
      if (stack.size() < 2) Fail(file, line, "unbalanced '}'");
      ParamValue g = stack.back();
      stack.pop_back();
      names.pop_back();
      add(m[1], g);
    } else if (std::regex_match(l, m, scalar)) {
      add(m[2], HeaderValue(m[1], m[3], file, line));
    } else if (std::regex_match(l, m, list)) {
      add_list(m[1], m[2], m[3], m[4]);
    } else if (l.find_first_not_of(" ") != std::string::npos) {
      Fail(file, line, "expected a field of a biotrack deployment header, found '" + l + "'");
    }
  }
  if (!done)
    Fail(file, 0, "expected a biotrack deployment header (struct Parameters { ... };), found none");
  return d;
}

// Parameters back to the config's YAML shape.
YAML::Node ToYaml(const ParamValue& v) {
  YAML::Node n;
  switch (v.type) {
    case Type::kBool:
      return YAML::Node(v.b ? "true" : "false");
    case Type::kInteger:
      return YAML::Node(std::to_string(v.i));
    case Type::kDouble:
      return YAML::Node(FormatNumber(v.d));
    case Type::kString:
      return YAML::Node(v.s);
    case Type::kBoolList:
      for (bool b : v.bools) n.push_back(b ? "true" : "false");
      return n;
    case Type::kIntegerList:
      for (auto i : v.integers) n.push_back(std::to_string(i));
      return n;
    case Type::kDoubleList:
      for (double d : v.doubles) n.push_back(FormatNumber(d));
      return n;
    case Type::kStringList:
      for (const auto& s : v.strings) n.push_back(s);
      return n;
    case Type::kGroup:
      // Appended, not looked up (n[key] searches the map: quadratic in the keys); the
      // parsers refused duplicate keys, so no key repeats.
      n = YAML::Node(YAML::NodeType::Map);
      for (const auto& e : v.children) n.force_insert(e.key, ToYaml(e.value));
      return n;
  }
  return n;
}

// A row-major list of dim*dim numbers back to the config's list of rows.
void UnflattenCovariances(YAML::Node filter, int dim) {
  if (!filter.IsMap()) return;  // the config reader names the wrong type
  for (const char* key : {"process_cov", "meas_cov"}) {
    YAML::Node c = filter[key];
    if (!c || !c.IsSequence() || static_cast<int>(c.size()) != dim * dim) continue;
    YAML::Node rows;
    for (int i = 0; i < dim; ++i) {
      YAML::Node row;
      for (int j = 0; j < dim; ++j) row.push_back(c[i * dim + j]);
      rows.push_back(row);
    }
    filter[key] = rows;
  }
}

ParamValue CovarianceParam(const Covariance& m) {
  ParamValue v = Scalar(Type::kDoubleList);
  const bool diagonal = m.isApprox(Eigen::MatrixXd(m.diagonal().asDiagonal()), 0.0);
  if (diagonal) {
    for (int i = 0; i < m.rows(); ++i) v.doubles.push_back(m(i, i));
  } else {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) v.doubles.push_back(m(i, j));
  }
  return v;
}

// The reference block as parameters: waypoints as a flat [x0, y0, x1, y1, ...] list (rcl has
// no nested lists), a CSV file by its absolute path (the robot must hold the same file there).
ParamValue ReferenceParam(const ReferenceConfig& r, const YAML::Node& node,
                          const std::string& base_dir) {
  ParamValue ref = FromYaml(node);
  for (auto& e : ref.children) {
    if (e.key == "points") {
      e.value = Scalar(Type::kDoubleList);
      for (const auto& pt : r.points) {
        e.value.doubles.push_back(pt[0]);
        e.value.doubles.push_back(pt[1]);
      }
    }
    if (e.key == "file") {
      std::filesystem::path f(r.file);
      if (f.is_relative()) f = std::filesystem::absolute(std::filesystem::path(base_dir) / f);
      e.value = String(f.lexically_normal().string());
    }
  }
  return ref;
}

// A ROS parameter name is dot-separated tokens of letters, digits and '_' starting with a
// letter. Provenance keys are free text (a tuner's constraint "k5*B5 > 1.2*delta5"): each is
// made legal, and a group whose key changed keeps the original as its `name`.
ParamValue RosLegalKeys(const ParamValue& v) {
  if (v.type != Type::kGroup) return v;
  ParamValue out = Group();
  std::set<std::string> used;
  for (const auto& e : v.children) {
    std::string k;
    for (char ch : e.key) {
      const bool ok = std::isalnum(static_cast<unsigned char>(ch)) != 0;
      if (ok)
        k += ch;
      else if (!k.empty() && k.back() != '_')
        k += '_';
    }
    while (!k.empty() && k.back() == '_') k.pop_back();
    if (k.empty() || !std::isalpha(static_cast<unsigned char>(k[0]))) k = "p_" + k;
    const std::string base = k;
    for (int i = 2; used.count(k); ++i) k = base + "_" + std::to_string(i);
    used.insert(k);
    ParamValue child = RosLegalKeys(e.value);
    if (k != e.key && child.type == Type::kGroup && !child.Find("name"))
      child.children.insert(child.children.begin(), {"name", String(e.key)});
    Add(&out, k, child);
  }
  return out;
}

}  // namespace

std::string ExportOptions::Validate() const {
  static const std::regex name(R"([A-Za-z][A-Za-z0-9_]*)");
  if (!std::regex_match(node, name))
    return "--node '" + node + "': must be a ROS name (a letter, then letters, digits or _)";
  if (!ros_namespace.empty() && !std::regex_match(ros_namespace, name))
    return "--namespace '" + ros_namespace +
           "': must be a ROS name (a letter, then letters, digits or _)";
  if (nav2)
    return "--template nav2: biotrack ships no Nav2 controller plugin, so it no longer writes a "
           "plugin block naming one; export --format ros2 and run the runtime's kinematic stage "
           "in your own plugin (README, \"Deploying on a robot\")";
  return "";
}

ParamValue DeploymentParameters(const SimConfig& config, const ExportOptions& options) {
  SimConfig c = config;
  // The scales a filter's covariances carry (provenance.biotrack_export.filter_cov_scales), so
  // that `export --check` can simulate the noise the config assumed rather than the inflated one
  // (ReadRecordedProvenance).
  ParamValue scales = Group();
  for (const char* name : {"velocity_filter", "pose_filter"}) {
    const FilterConfig& f = std::string(name) == "velocity_filter" ? c.estimation.velocity_filter
                                                                   : c.estimation.pose_filter;
    if (!c.estimation.enabled || f.type == FilterConfig::Type::kNone ||
        (CovScale(f.process_cov_scale) == 1 && CovScale(f.meas_cov_scale) == 1))
      continue;
    ParamValue g = Group();
    Add(&g, provenance::kProcessCovScale, Double(CovScale(f.process_cov_scale)));
    Add(&g, provenance::kMeasCovScale, Double(CovScale(f.meas_cov_scale)));
    Add(&scales, name, g);
  }
  // A filter without its own covariances assumes the truth in `noise`: on a robot there is no
  // such truth, so the deployment states the numbers the filter would use, its covariance
  // scales (a tuned process_cov_scale) multiplied in and then left out (absent means 1).
  auto fill = [](FilterConfig* f, const NoiseModelConfig& truth) {
    if (f->type == FilterConfig::Type::kNone) return;
    if (f->process_cov.size() == 0) f->process_cov = truth.process_cov;
    if (f->meas_cov.size() == 0) f->meas_cov = truth.meas_cov;
    f->process_cov *= CovScale(f->process_cov_scale);
    f->meas_cov *= CovScale(f->meas_cov_scale);
    f->process_cov_scale = f->meas_cov_scale = std::numeric_limits<double>::quiet_NaN();
  };
  fill(&c.estimation.velocity_filter, c.noise.velocity);
  fill(&c.estimation.pose_filter, c.noise.pose);
  const YAML::Node node = SimConfigToNode(c);

  ParamValue p = Group();
  Add(&p, "robot", FromYaml(node["robot"]));
  Add(&p, "controller", FromYaml(node["controller"]));
  Add(&p, "sample_time", Double(c.simulation.sample_time));
  Add(&p, "reference_derivative", String(node["simulation"]["reference_derivative"].Scalar()));
  Add(&p, "reference", ReferenceParam(c.reference, node["reference"], c.base_dir));
  Add(&p, "initial_state", FromYaml(node["initial_state"]));
  if (c.estimation.enabled) {
    ParamValue est = FromYaml(node["estimation"]);
    // Covariances as flat lists (rcl has no nested lists).
    for (auto& f : est.children) {
      FilterConfig* fc =
          f.key == "velocity_filter" ? &c.estimation.velocity_filter : &c.estimation.pose_filter;
      for (auto& e : f.value.children) {
        if (e.key == "process_cov") e.value = CovarianceParam(fc->process_cov);
        if (e.key == "meas_cov") e.value = CovarianceParam(fc->meas_cov);
      }
    }
    Add(&p, "estimation", est);
  }
  ParamValue prov = Group();
  ParamValue exp = Group();
  Add(&exp, "tool_version", String(kVersion));
  Add(&exp, "git_revision", String(kGitRevision));
  if (!options.source.empty()) Add(&exp, "source", String(options.source));
  if (!scales.children.empty()) Add(&exp, provenance::kFilterCovScales, scales);
  Add(&prov, provenance::kExport, exp);
  if (!c.provenance_yaml.empty()) {
    const YAML::Node tuned = YAML::Load(c.provenance_yaml);
    if (tuned.IsMap()) {
      for (const auto& e : FromYaml(tuned).children)
        if (e.key != provenance::kExport) prov.children.push_back(e);
    } else {
      Add(&prov, "text", String(c.provenance_yaml));
    }
  }
  Add(&p, "provenance", RosLegalKeys(prov));
  return p;
}

std::string ExportConfig(const SimConfig& config, const ExportOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw InputError(problem);
  const ParamValue params = DeploymentParameters(config, options);
  switch (options.format) {
    case ExportFormat::kRos2:
      return WriteRos2(params, options);
    case ExportFormat::kJson:
      return WriteJson(params, options);
    case ExportFormat::kHeader:
      return WriteHeader(params, options);
  }
  return "";
}

std::string ExportExtension(ExportFormat format) {
  switch (format) {
    case ExportFormat::kRos2:
      return ".yaml";
    case ExportFormat::kJson:
      return ".json";
    case ExportFormat::kHeader:
      return ".h";
  }
  return "";
}

const char* ExportFormatName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kRos2:
      return "ros2";
    case ExportFormat::kJson:
      return "json";
    case ExportFormat::kHeader:
      return "header";
  }
  return "";
}

ExportFormat ParseExportFormat(const std::string& name, const std::string& what) {
  for (const ExportFormat f : {ExportFormat::kRos2, ExportFormat::kJson, ExportFormat::kHeader})
    if (name == ExportFormatName(f)) return f;
  throw InputError(what + ": expected ros2 | json | header, found '" + name + "'");
}

DeploymentFile ParseDeployment(const std::string& text, const std::string& file) {
  // A UTF-8 byte order mark (some Windows editors write one) is not part of the content: a JSON
  // file that starts with one is still JSON.
  const size_t bom = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  const auto first = text.find_first_not_of(" \t\r\n", bom);
  if (first == std::string::npos) Fail(file, 0, "empty file; expected a deployment file");
  try {
    DeploymentFile d;
    if (text[first] == '{')
      d = ParseJsonDeployment(text, file);
    else if (text.find("#pragma once") != std::string::npos ||
             text.find("struct Parameters {") != std::string::npos)
      d = ParseHeader(text, file);
    else
      d = ParseRos2(text, file);
    d.file = file;
    return d;
  } catch (const YAML::Exception& e) {
    Fail(file, e.mark.is_null() ? 0 : e.mark.line + 1, "unreadable value: " + e.msg);
  } catch (const std::logic_error& e) {  // out_of_range, invalid_argument from conversions
    Fail(file, 0, std::string("unreadable value: ") + e.what());
  }
}

DeploymentFile ReadDeploymentFile(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > (64u << 20))
    Fail(path, 0,
         std::to_string(size) + " bytes is too large for a deployment file (limit 64 MiB)");
  const std::string text = ReadFile(path);
  if (text.find('\0') != std::string::npos)
    Fail(path, 0,
         "binary data (a NUL byte); expected a deployment file (YAML, JSON or C++ header)");
  return ParseDeployment(text, path);
}

namespace {
SimConfig ApplyDeploymentUnguarded(const SimConfig& base, const DeploymentFile& d);
}  // namespace

SimConfig ApplyDeployment(const SimConfig& base, const DeploymentFile& d) {
  // yaml-cpp throws on a subscript of a scalar where a crafted file has one: bad input, exit 1.
  try {
    return ApplyDeploymentUnguarded(base, d);
  } catch (const YAML::Exception& e) {
    throw InputError((d.file.empty() ? "deployment" : d.file) + ": unreadable value: " + e.msg);
  }
}

namespace {
SimConfig ApplyDeploymentUnguarded(const SimConfig& base, const DeploymentFile& d) {
  static const std::set<std::string> known = {"robot",         "controller",          "sample_time",
                                              "estimation",    "provenance",          "reference",
                                              "initial_state", "reference_derivative"};
  const std::string where = d.format == ExportFormat::kRos2 && !d.node.empty()
                                ? d.node + ".ros__parameters"
                            : d.format == ExportFormat::kHeader ? "Parameters"
                                                                : "parameters";
  const std::string file = d.file.empty() ? "deployment" : d.file;
  for (const auto& e : d.parameters.children)
    if (!known.count(e.key))
      throw InputError(file + ": " + where + "." + e.key +
                       ": unknown parameter; expected robot, controller, sample_time, "
                       "reference_derivative, reference, initial_state, estimation, provenance");
  for (const char* key : {"robot", "controller", "sample_time"})
    if (!d.parameters.Find(key)) throw InputError(file + ": " + where + ": missing '" + key + "'");
  // A robot runs on what the file holds, so every robot and controller value biotrack writes
  // must be there: a missing gain must not be checked at biotrack's default. The model's
  // friction and bias may be absent: their default, none, is what files written before they
  // existed meant; so may the measurement range or any of its keys (a reading's plausibility,
  // not the model), which then have their defaults.
  const ParamValue expected = DeploymentParameters(base, {});
  std::function<void(const ParamValue&, const ParamValue&, const std::string&)> require =
      [&](const ParamValue& want, const ParamValue& have, const std::string& path) {
        for (const auto& e : want.children) {
          const ParamValue* h = have.type == Type::kGroup ? have.Find(e.key) : nullptr;
          const bool optional =
              (path == "robot." && (e.key == "viscous_friction" || e.key == "accel_bias")) ||
              (path == "controller." && e.key == "measurement_range") ||
              path == "controller.measurement_range.";
          if (!h && optional) continue;
          if (!h)
            throw InputError(file + ": " + where + "." + path + e.key +
                             ": missing; a deployment file must carry every robot and "
                             "controller parameter that biotrack export writes");
          if (e.value.type == Type::kGroup) require(e.value, *h, path + e.key + ".");
        }
      };
  for (const char* key : {"robot", "controller"})
    require(*expected.Find(key), *d.parameters.Find(key), std::string(key) + ".");
  // A number written as text ("1.0" in YAML or JSON, !!str 5.0) reads back here as a number but
  // a ROS 2 node declares it a string parameter: refuse it wherever a value is read.
  std::function<void(const ParamValue&, const std::string&)> no_quoted_numbers =
      [&](const ParamValue& v, const std::string& path) {
        double x;
        auto check = [&](const std::string& text, const std::string& at) {
          if (ParseNumber(text, &x))
            throw InputError(file + ": " + where + "." + at + ": expected a number, found the " +
                             "string \"" + text + "\" (quoted or tagged !!str: a ROS 2 node " +
                             "loads it as text); write the number unquoted");
        };
        if (v.type == Type::kString) check(v.s, path);
        if (v.type == Type::kStringList)
          for (size_t i = 0; i < v.strings.size(); ++i)
            check(v.strings[i], path + "[" + std::to_string(i) + "]");
        if (v.type == Type::kGroup)
          for (const auto& e : v.children) no_quoted_numbers(e.value, path + "." + e.key);
      };
  for (const auto& e : d.parameters.children)
    if (e.key != "provenance") no_quoted_numbers(e.value, e.key);
  if (const ParamValue* dt = d.parameters.Find("sample_time");
      dt->type == Type::kDouble && dt->d > base.simulation.duration)
    throw InputError(file + ": " + where + ".sample_time: expected a control period <= " +
                     FormatNumber(base.simulation.duration) + " s (the checked run), found " +
                     FormatNumber(dt->d));
  // The checked run is sampled at the file's period: name the file's key, not the run's
  // duration, when the period is too short for a run of at most kMaxOutputSamples samples.
  if (const ParamValue* dt = d.parameters.Find("sample_time");
      dt->type == Type::kDouble && dt->d > 0 &&
      base.simulation.duration / dt->d > kMaxOutputSamples)
    throw InputError(file + ": " + where + ".sample_time: expected a control period >= " +
                     FormatNumber(base.simulation.duration / kMaxOutputSamples) +
                     " s (the checked run of " + FormatNumber(base.simulation.duration) +
                     " s takes at most " + FormatNumber(kMaxOutputSamples) + " periods), found " +
                     FormatNumber(dt->d));
  YAML::Node root = SimConfigToNode(base);
  root["robot"] = ToYaml(*d.parameters.Find("robot"));
  root["controller"] = ToYaml(*d.parameters.Find("controller"));
  root["simulation"]["sample_time"] = ToYaml(*d.parameters.Find("sample_time"));
  // The base's duration must stay a whole number of control periods: round it up if the
  // deployment's period does not divide it (only the parts a deployment lacks come from base).
  if (const ParamValue* dt = d.parameters.Find("sample_time");
      dt->type == Type::kDouble && dt->d > 0 && std::isfinite(dt->d)) {
    const double n = base.simulation.duration / dt->d;
    if (std::abs(n - std::round(n)) > 1e-9 * n)
      root["simulation"]["duration"] = FormatNumber(std::ceil(n) * dt->d);
  }
  if (const ParamValue* rd = d.parameters.Find("reference_derivative")) {
    root["simulation"]["reference_derivative"] = ToYaml(*rd);
    // Backward differences exist only per sample: a deployment that asks for them is sampled.
    if (rd->type == Type::kString && rd->s == "backward_difference")
      root["simulation"]["mode"] = "sampled";
  }
  // Waypoints as the file's flat [x0, y0, x1, y1, ...] list go straight into the config after it
  // is read (a YAML node per number cost about 2.6 kB a point: 266 MB for 100 000), the reader
  // seeing two stand-in points; any other shape goes through the reader and its message.
  const ParamValue* flat_points = nullptr;
  if (const ParamValue* ref = d.parameters.Find("reference")) {
    const ParamValue* pts = ref->type == Type::kGroup ? ref->Find("points") : nullptr;
    if (pts && pts->type == Type::kDoubleList && pts->doubles.size() % 2 == 0) flat_points = pts;
    YAML::Node r;
    if (flat_points) {
      ParamValue without = Group();
      for (const auto& e : ref->children)
        if (e.key != "points") without.children.push_back(e);
      r = ToYaml(without);
      r["points"] = YAML::Load("[[0, 0], [1, 0]]");
    } else {
      r = ToYaml(*ref);
    }
    root["reference"] = r;
  }
  if (const ParamValue* init = d.parameters.Find("initial_state"))
    root["initial_state"] = ToYaml(*init);
  if (const ParamValue* est = d.parameters.Find("estimation")) {
    // A filter in a deployment states its own covariances: a robot has no `noise` truth for the
    // config reader to fall back on (export writes both).
    for (const char* filter : {"velocity_filter", "pose_filter"}) {
      const ParamValue* f = est->type == Type::kGroup ? est->Find(filter) : nullptr;
      const ParamValue* type = f && f->type == Type::kGroup ? f->Find("type") : nullptr;
      if (!type || (type->type == Type::kString && type->s == "none")) continue;
      for (const char* cov : {"process_cov", "meas_cov"})
        if (!f->Find(cov))
          throw InputError(file + ": " + where + ".estimation." + filter + "." + cov +
                           ": missing; a deployed filter must state the covariance it assumes "
                           "(biotrack export writes it; a robot has no simulated noise to take "
                           "it from)");
    }
    YAML::Node e = ToYaml(*est);
    if (e.IsMap() && e["velocity_filter"]) UnflattenCovariances(e["velocity_filter"], 2);
    if (e.IsMap() && e["pose_filter"]) UnflattenCovariances(e["pose_filter"], 3);
    // Keys a file written before they existed lacks mean what that file meant: a pose filter
    // without input_uncertainty took its input as exact (none), an ASIF/AESIF without
    // post_switch_c used the switch's boundary after a switch (0); not today's defaults. A filter
    // of type none has neither key.
    for (const char* filter : {"velocity_filter", "pose_filter"}) {
      if (!e.IsMap() || !e[filter] || !e[filter].IsMap() || !e[filter]["type"]) continue;
      const std::string type = e[filter]["type"].as<std::string>("");
      if (type == "none" || type.empty()) continue;
      if (std::string(filter) == "pose_filter" && !e[filter]["input_uncertainty"])
        e[filter]["input_uncertainty"] = "none";
      if ((type == "asif" || type == "aesif") && !e[filter]["post_switch_c"])
        e[filter]["post_switch_c"] = 0;
    }
    root["estimation"] = e;
    root["simulation"]["mode"] = "sampled";
  } else {
    root.remove("estimation");
  }
  root.remove("provenance");
  if (const ParamValue* prov = d.parameters.Find("provenance")) root["provenance"] = ToYaml(*prov);
  // A reference the file carries names its CSV (export writes an absolute path) relative to the
  // file's own folder, as a config's does: not to the working directory of whoever loads it.
  std::string dir = base.base_dir;
  if (d.parameters.Find("reference") && !d.file.empty()) {
    dir = std::filesystem::path(d.file).parent_path().string();
    if (dir.empty()) dir = ".";
  }
  SimConfig config = ParseSimConfig(root, file + ": " + where, dir, {});
  if (flat_points && config.reference.type == ReferenceConfig::Type::kWaypoints) {
    const std::vector<double>& xy = flat_points->doubles;
    config.reference.points.resize(xy.size() / 2);
    for (size_t i = 0; i < xy.size(); ++i) {
      if (!std::isfinite(xy[i]))
        throw InputError(file + ": " + where + ": reference.points[" + std::to_string(i / 2) +
                         "][" + std::to_string(i % 2) + "]: expected a finite number, found " +
                         FormatNumber(xy[i]));
      config.reference.points[i / 2][i % 2] = xy[i];
    }
    // The reader's checks of the points (at least two, no repeats), on the real ones.
    ValidateSimConfig(&config, file + ": " + where);
  }
  return config;
}

}  // namespace

RecordedProvenance ReadRecordedProvenance(const DeploymentFile& d) {
  RecordedProvenance r;
  const ParamValue* prov = d.parameters.Find("provenance");
  if (!prov || prov->type != Type::kGroup) return r;
  auto find = [](const ParamValue* group, const char* key) -> const ParamValue* {
    return group && group->type == Type::kGroup ? group->Find(key) : nullptr;
  };
  auto number = [](const ParamValue* x) -> std::optional<double> {
    if (x && x->type == Type::kDouble && std::isfinite(x->d)) return x->d;
    if (x && x->type == Type::kInteger) return static_cast<double>(x->i);
    return std::nullopt;
  };
  if (const ParamValue* b = find(prov, provenance::kDisturbanceBound);
      b && b->type == Type::kDoubleList && b->doubles.size() == 2 && b->doubles[0] >= 0 &&
      b->doubles[1] >= 0 && std::isfinite(b->doubles[0]) && std::isfinite(b->doubles[1])) {
    r.disturbance_bound = std::array<double, 2>{b->doubles[0], b->doubles[1]};
  } else {  // files written before disturbance_bound: the margin constraints' limits
    std::array<double, 2> bound{0.0, 0.0};
    bool both = true;
    for (size_t i = 0; i < 2; ++i) {
      const ParamValue* limit =
          find(find(find(prov, provenance::kConstraints), provenance::kBoundConstraints[i]),
               provenance::kConstraintLimit);
      const bool usable =
          limit && limit->type == Type::kDouble && limit->d >= 0 && std::isfinite(limit->d);
      both = both && usable;
      if (usable) bound[i] = limit->d;
    }
    if (both) r.disturbance_bound = bound;
  }
  const ParamValue* v = find(prov, provenance::kVerification);
  for (auto [key, out] : {std::pair{provenance::kTrackingTolerance, &r.tracking_tolerance},
                          std::pair{provenance::kDuration, &r.duration}})
    if (const std::optional<double> x = number(find(v, key)); x && *x > 0) *out = *x;
  const ParamValue* scales = find(find(prov, provenance::kExport), provenance::kFilterCovScales);
  for (auto [name, out] : {std::pair{"velocity_filter", &r.velocity_filter_scales},
                           std::pair{"pose_filter", &r.pose_filter_scales}}) {
    const ParamValue* s = find(scales, name);
    if (!s) continue;
    RecordedProvenance::CovScales c;
    for (auto [key, field] : {std::pair{provenance::kProcessCovScale, &c.process},
                              std::pair{provenance::kMeasCovScale, &c.meas}})
      if (const ParamValue* x = find(s, key);
          x && x->type == Type::kDouble && x->d > 0 && std::isfinite(x->d))
        *field = x->d;
    *out = c;
  }
  return r;
}

}  // namespace biotrack
