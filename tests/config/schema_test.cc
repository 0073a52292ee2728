// The config reference (biotrack schema, docs/config.md) against the readers themselves: every
// map's accepted keys, as the reader's own "unknown key" message lists them, are the keys the
// reference lists for that map; every key is documented; docs/config.md lists every key.
#include "biotrack/config/schema.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "biotrack/campaign/campaign.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/tuning/problem.h"
#include "biotrack/tuning/problem_schema.h"
#include "test_util.h"

namespace biotrack {
namespace {

std::string Parent(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? "" : key.substr(0, dot);
}
std::string Leaf(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

// The key list of the reader's "unknown key ...; the keys here are: a, b, c" message.
std::set<std::string> KeysInMessage(const std::string& message) {
  const std::string marker = "the keys here are: ";
  const auto at = message.find(marker);
  EXPECT_NE(at, std::string::npos) << message;
  std::set<std::string> keys;
  if (at == std::string::npos) return keys;
  std::stringstream s(message.substr(at + marker.size()));
  for (std::string k; std::getline(s, k, ',');) {
    while (!k.empty() && k.front() == ' ') k.erase(0, 1);
    keys.insert(k);
  }
  return keys;
}

// A YAML tree with `leaf` set at the dotted `path` ("faults[]" becomes a one-item list).
YAML::Node TreeWith(const std::string& path, const std::map<std::string, std::string>& leaves) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [k, v] : leaves) map[k] = v;
  if (path.empty()) return map;
  std::vector<std::string> parts;
  std::stringstream s(path);
  for (std::string p; std::getline(s, p, '.');) parts.push_back(p);
  // Built inside out; each level a new node (assigning one YAML::Node to another that is already
  // defined overwrites what it refers to: `node = up` would turn the leaf map into its parent).
  std::vector<YAML::Node> levels{map};
  for (size_t i = parts.size(); i-- > 0;) {
    const std::string& part = parts[i];
    YAML::Node up(YAML::NodeType::Map);
    if (part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0) {
      YAML::Node list(YAML::NodeType::Sequence);
      list.push_back(levels.back());
      up[part.substr(0, part.size() - 2)] = list;
    } else {
      up[part] = levels.back();
    }
    levels.push_back(up);
  }
  return levels.back();
}

std::string ReaderMessage(const YAML::Node& root) {
  try {
    ParseSimConfig(root, "probe.yaml", ".", {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

std::vector<std::string> Types(const SchemaEntry& type_entry) {
  std::vector<std::string> out;
  std::stringstream s(type_entry.type.substr(std::string("one of ").size()));
  for (std::string t; std::getline(s, t, '|');) {
    while (!t.empty() && t.front() == ' ') t.erase(0, 1);
    while (!t.empty() && t.back() == ' ') t.pop_back();
    out.push_back(t);
  }
  return out;
}

// `when` is "type: a, b" (a block's type) or "kind: a, b" (a list item's kind).
bool AppliesTo(const SchemaEntry& e, const std::string& type) {
  if (e.when.empty()) return true;
  std::stringstream s(e.when.substr(e.when.find(": ") + 2));
  for (std::string t; std::getline(s, t, ',');) {
    while (!t.empty() && t.front() == ' ') t.erase(0, 1);
    if (t == type) return true;
  }
  return false;
}

TEST(ConfigSchema, EveryMapListsExactlyTheKeysTheReaderAccepts) {
  const std::vector<SchemaEntry> schema = SimConfigSchema();
  // Every map (every proper prefix of a key) with its entries and its sub-maps.
  std::map<std::string, std::vector<SchemaEntry>> leaves;
  std::map<std::string, std::set<std::string>> submaps;
  for (const SchemaEntry& e : schema) {
    leaves[Parent(e.key)].push_back(e);
    for (std::string k = e.key; !Parent(k).empty(); k = Parent(k)) {
      std::string child = Leaf(Parent(k));
      if (child.size() > 2 && child.compare(child.size() - 2, 2, "[]") == 0)
        child.resize(child.size() - 2);
      submaps[Parent(Parent(k))].insert(child);
      leaves[Parent(k)];  // every map is probed, also one without leaves of its own
    }
  }
  int probed = 0;
  for (const auto& [path, entries] : leaves) {
    // The key that chooses the others: a block's `type`, a list item's `kind`.
    const SchemaEntry* type = nullptr;
    for (const SchemaEntry& e : entries)
      if (Leaf(e.key) == "type" || Leaf(e.key) == "kind") type = &e;
    const std::vector<std::string> types = type ? Types(*type) : std::vector<std::string>{""};
    for (const std::string& t : types) {
      std::map<std::string, std::string> probe{{"zz_not_a_key", "1"}};
      if (type) probe[Leaf(type->key)] = t;
      const std::string message = ReaderMessage(TreeWith(path, probe));
      std::set<std::string> expected = submaps[path];
      for (const SchemaEntry& e : entries)
        if (AppliesTo(e, t)) expected.insert(Leaf(e.key));
      EXPECT_EQ(KeysInMessage(message), expected) << "map '" << path << "' type " << t;
      ++probed;
    }
  }
  // Every map of the config, and each reference, disturbance and filter type and fault kind,
  // was probed.
  EXPECT_GT(probed, 30);
}

TEST(ConfigSchema, EveryKeyIsDocumented) {
  for (const SchemaEntry& e : SimConfigSchema()) {
    EXPECT_FALSE(e.meaning.empty()) << e.key << ": add its meaning to Docs() in schema.cc";
    EXPECT_FALSE(e.type.empty()) << e.key;
  }
  for (const SchemaEntry& e : tuning::TuningProblemSchema())
    EXPECT_FALSE(e.meaning.empty()) << e.key;
}

TEST(ConfigSchema, DefaultsAreTheConfigDefaults) {
  // The defaults come from a default-constructed config: spot checks against the paper's values.
  std::map<std::string, std::string> d;
  for (const SchemaEntry& e : SimConfigSchema()) d[e.key] = e.default_value;
  EXPECT_EQ(d["robot.mass"], "5.0");
  EXPECT_EQ(d["robot.torque_limit"], ".inf");
  EXPECT_EQ(d["controller.dynamic.neuron4.A"], "8.0");
  EXPECT_EQ(d["reference.type"], "circle");
  EXPECT_EQ(d["disturbance.type"], "none");
  EXPECT_EQ(d["reference.end"], "stop");
  EXPECT_EQ(d["noise.velocity.process_cov"], "[0.00015, 1e-04]");  // FormatNumber, shortest
}

TEST(ConfigSchema, TuningProblemMapsAcceptTheirListedKeys) {
  // Each map of a problem, given an unknown key, lists the reference's keys for that map.
  const std::string dir = testing::TempDir("schema-problem");
  const std::string base = testing::SourcePath("configs/paper/circle_bb_bsmc.yaml");
  const std::string good =
      "base: " + base +
      "\nparameters: {controller.dynamic.k4: [0.5, 2.0]}\nobjective: {ise: {e1: 1.0}}\n";
  const std::map<std::string, std::string> probes = {
      {"", good + "zz_not_a_key: 1\n"},
      {"scenarios[]", good + "scenarios: [{name: a, zz_not_a_key: 1}]\n"},
      {"objective", "base: " + base +
                        "\nparameters: {controller.dynamic.k4: [0.5, 2.0]}\nobjective: {ise: "
                        "{e1: 1.0}, zz_not_a_key: 1}\n"},
      {"objective.ise", "base: " + base +
                            "\nparameters: {controller.dynamic.k4: [0.5, 2.0]}\nobjective: {ise: "
                            "{e1: 1.0, zz_not_a_key: 1}}\n"},
      {"constraints", good + "constraints: {zz_not_a_key: 1}\n"},
      {"optimizer", good + "optimizer: {zz_not_a_key: 1}\n"},
      {"campaign", good + "campaign: {samples: 1, zz_not_a_key: 1}\n"},
  };
  for (const auto& [path, text] : probes) {
    std::ofstream(dir + "/p.yaml") << text;
    std::string message = "(accepted)";
    try {
      tuning::LoadTuningProblem(dir + "/p.yaml");
    } catch (const InputError& e) {
      message = e.what();
    }
    std::set<std::string> expected;
    for (const std::string& k : tuning::ProblemKeysUnder(path)) expected.insert(k);
    EXPECT_FALSE(expected.empty()) << path;
    EXPECT_EQ(KeysInMessage(message), expected) << "map '" << path << "': " << message;
  }
}

TEST(ConfigSchema, TheCampaignBlockListsTheKeysItsReaderAccepts) {
  std::string message = "(accepted)";
  try {
    ParseCampaignSpec(YAML::Load("{samples: 2, zz_not_a_key: 1}"), "probe.yaml: campaign");
  } catch (const InputError& e) {
    message = e.what();
  }
  std::set<std::string> expected;
  for (const SchemaEntry& e : CampaignBlockSchema())
    if (Parent(e.key) == "campaign") expected.insert(Leaf(e.key));
  EXPECT_EQ(KeysInMessage(message), expected) << message;
}

TEST(ConfigSchema, TheDocumentListsEveryKey) {
  std::ifstream in(testing::SourcePath("docs/config.md"));
  ASSERT_TRUE(in) << "docs/config.md missing: run `biotrack schema > docs/config.md`";
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  std::vector<SchemaEntry> all = SimConfigSchema();
  for (const SchemaEntry& e : CampaignBlockSchema()) all.push_back(e);
  for (const SchemaEntry& e : tuning::TuningProblemSchema()) all.push_back(e);
  for (const SchemaEntry& e : all)
    EXPECT_NE(doc.find("| `" + e.key + "` |"), std::string::npos)
        << e.key << " is not in docs/config.md: regenerate it with `biotrack schema > "
        << "docs/config.md`";
}

}  // namespace
}  // namespace biotrack
