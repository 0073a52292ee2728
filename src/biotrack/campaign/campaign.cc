#include "biotrack/campaign/campaign.h"
#include "biotrack/core/internal/hash.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/number.h"
#include "biotrack/core/random.h"

namespace biotrack {

namespace {

std::string Describe(const YAML::Node& n) {
  if (!n || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list of " + std::to_string(n.size());
  if (n.IsMap()) return "a map";
  return "an unreadable value";
}

std::string Line(const YAML::Node& n) {
  if (n && !n.Mark().is_null()) return " (line " + std::to_string(n.Mark().line + 1) + ")";
  return "";
}

// 64-bit FNV-1a: gives each varied key its own random stream, so a key's values do not change
// when other keys are added to the block.
std::uint64_t HashKey(const std::string& s) { return Fnv1a(s); }

bool ScalarNumber(const YAML::Node& n, double* x) {
  if (!n || !n.IsScalar()) return false;
  return ParseNumber(n.Scalar(), x) && std::isfinite(*x);
}

// A choice word goes into a CSV cell unquoted, so it keeps to a safe alphabet.
bool SafeWord(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
          c == '+'))
      return false;
  return true;
}

std::string Cell(double x) {
  char buf[32];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, ptr);
}

// Reads [x1, ..., xd] or a number; dim 0 = a number.
std::vector<double> ReadNumbers(const YAML::Node& n, const std::string& where, int* dim,
                                const char* what) {
  std::vector<double> out;
  double x;
  if (ScalarNumber(n, &x)) {
    *dim = 0;
    out.push_back(x);
    return out;
  }
  if (n && n.IsSequence() && n.size() > 0) {
    for (size_t i = 0; i < n.size(); ++i) {
      if (!ScalarNumber(n[i], &x))
        throw InputError(where + Line(n[i]) + ": expected " + what + " as a finite number, found " +
                         Describe(n[i]));
      out.push_back(x);
    }
    *dim = static_cast<int>(n.size());
    return out;
  }
  throw InputError(where + Line(n) + ": expected " + what +
                   " (a finite number, or a list of numbers for a list key), found " + Describe(n));
}

VariedKey ParseVaried(const std::string& key, const YAML::Node& dist, const std::string& where) {
  VariedKey v;
  v.key = key;
  const std::string forms =
      "{uniform: [lo, hi]}, {normal: [mean, std]} or {choice: [a, b, ...]} (lists for a list key: "
      "{normal: [[m1, m2], [s1, s2]]})";
  if (!dist.IsMap() || dist.size() != 1)
    throw InputError(where + Line(dist) + ": expected one distribution, " + forms + ", found " +
                     Describe(dist) +
                     (dist.IsMap() ? " of " + std::to_string(dist.size()) + " keys" : ""));
  const auto it = dist.begin();
  const std::string kind = it->first.IsScalar() ? it->first.Scalar() : "?";
  const YAML::Node args = it->second;
  const std::string at = where + "." + kind;
  if (kind == "uniform" || kind == "normal") {
    v.kind = kind == "uniform" ? VariedKey::Kind::kUniform : VariedKey::Kind::kNormal;
    const char* first = kind == "uniform" ? "lo" : "mean";
    const char* second = kind == "uniform" ? "hi" : "std";
    if (!args.IsSequence() || args.size() != 2)
      throw InputError(at + Line(args) + ": expected [" + first + ", " + second + "], found " +
                       Describe(args));
    int d0 = 0, d1 = 0;
    v.a = ReadNumbers(args[0], at + "[0]", &d0, first);
    v.b = ReadNumbers(args[1], at + "[1]", &d1, second);
    if (d0 != d1)
      throw InputError(at + Line(args) + ": " + first + " and " + second +
                       " must have the same shape, found " + Describe(args[0]) + " and " +
                       Describe(args[1]));
    v.dim = d0;
    for (size_t i = 0; i < v.a.size(); ++i) {
      const std::string idx = v.dim ? "[" + std::to_string(i) + "]" : "";
      if (v.kind == VariedKey::Kind::kUniform && !(v.a[i] < v.b[i]))
        throw InputError(at + Line(args) + ": lo" + idx + " must be < hi" + idx + ", found " +
                         Cell(v.a[i]) + " and " + Cell(v.b[i]) + " (for a fixed value use --set)");
      if (v.kind == VariedKey::Kind::kNormal && !(v.b[i] >= 0))
        throw InputError(at + Line(args) + ": std" + idx + " must be >= 0, found " + Cell(v.b[i]));
    }
    return v;
  }
  if (kind == "choice") {
    v.kind = VariedKey::Kind::kChoice;
    if (!args.IsSequence() || args.size() == 0)
      throw InputError(at + Line(args) + ": expected a non-empty list of options, found " +
                       Describe(args));
    const bool lists = args[0].IsSequence();
    for (size_t i = 0; i < args.size(); ++i) {
      const std::string ip = at + "[" + std::to_string(i) + "]";
      const YAML::Node o = args[i];
      if (lists) {
        int d = 0;
        if (!o.IsSequence())
          throw InputError(ip + Line(o) +
                           ": expected a list of numbers like the first option, found " +
                           Describe(o));
        std::vector<double> x = ReadNumbers(o, ip, &d, "an option");
        if (!v.lists.empty() && static_cast<int>(x.size()) != v.dim)
          throw InputError(ip + Line(o) + ": expected a list of " + std::to_string(v.dim) +
                           " numbers like the first option, found " + Describe(o));
        v.dim = d;
        v.lists.push_back(x);
      } else {
        if (!o.IsScalar())
          throw InputError(ip + Line(o) +
                           ": expected a number or a word like the first option, found " +
                           Describe(o));
        double x;
        const bool number = ScalarNumber(o, &x);
        if (i == 0) v.choice_numeric = number;
        if (number != v.choice_numeric)
          throw InputError(ip + Line(o) + ": options must be all numbers or all words, found " +
                           Describe(o));
        if (number) {
          v.words.push_back(Cell(x));
        } else {
          if (!SafeWord(o.Scalar()))
            throw InputError(ip + Line(o) +
                             ": a word option may use letters, digits and _ - . + only, found " +
                             Describe(o));
          v.words.push_back(o.Scalar());
        }
      }
    }
    return v;
  }
  std::string hint;
  for (const char* known : {"uniform", "normal", "choice"})
    if (EditDistance(kind, known) <= 2) hint = std::string(" (did you mean '") + known + "'?)";
  throw InputError(where + Line(it->first) + ": unknown distribution '" + kind + "'" + hint +
                   "; expected " + forms);
}

// A distribution is a map naming one (or a map of plain values: a misspelt name, reported by
// ParseVaried); any other map nests keys, so `vary: {robot: {mass: {uniform: ...}}}` (what
// --set campaign.vary.robot.mass=... builds) is `robot.mass`.
bool IsDistribution(const YAML::Node& n) {
  if (!n.IsMap()) return true;
  bool all_plain = true;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : "";
    if (k == "uniform" || k == "normal" || k == "choice") return true;
    all_plain = all_plain && !it->second.IsMap();
  }
  return all_plain;
}

void CollectVaried(const YAML::Node& map, const std::string& prefix, const std::string& where,
                   CampaignSpec* spec) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string part = it->first.IsScalar() ? it->first.Scalar() : "";
    const std::string key = prefix.empty() ? part : prefix + "." + part;
    if (part.empty() || key == "seed" || key == "campaign" || key.rfind("campaign.", 0) == 0 ||
        part.front() == '.' || part.back() == '.' || part.find("..") != std::string::npos)
      throw InputError(where + Line(it->first) +
                       ": expected a dotted config key (not seed or campaign), found " +
                       Describe(it->first));
    if (!IsDistribution(it->second)) {
      CollectVaried(it->second, key, where, spec);
      continue;
    }
    for (const VariedKey& seen : spec->vary)
      if (seen.key == key) throw InputError(where + "." + key + ": the key appears twice");
    spec->vary.push_back(ParseVaried(key, it->second, where + "." + key));
  }
}

// The node at a dotted key of a tree, or an empty node.
YAML::Node Lookup(const YAML::Node& root, const std::string& key) {
  YAML::Node n = YAML::Clone(root);
  size_t start = 0;
  while (true) {
    const size_t dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!n.IsMap() || !n[part]) return YAML::Node();
    n = n[part];
    if (dot == std::string::npos) return n;
    start = dot + 1;
  }
}

YAML::Node ValueNode(const VariedKey& v, const std::vector<double>& x) {
  if (v.dim == 0) return YAML::Node(FormatNumber(x[0]));
  YAML::Node seq(YAML::NodeType::Sequence);
  for (double e : x) seq.push_back(FormatNumber(e));
  return seq;
}

Override MakeOverride(const VariedKey& v, const YAML::Node& value, const std::string& text,
                      const std::string& suffix) {
  Override o;
  o.key = v.key;
  o.value = value;
  o.origin = "campaign.vary." + v.key + " = " + text + suffix;
  return o;
}

std::string ListText(const std::vector<double>& x) {
  std::string s = "[";
  for (size_t i = 0; i < x.size(); ++i) s += (i ? ", " : "") + Cell(x[i]);
  return s + "]";
}

SimConfig ConfigFromTree(YAML::Node tree, const std::string& base_dir,
                         const std::vector<Override>& overrides, std::uint64_t seed,
                         const std::string& label) {
  for (const Override& o : overrides) ApplyOverride(tree, o);
  tree.remove("campaign");
  tree["seed"] = std::to_string(seed);
  return ParseSimConfig(tree, label, base_dir, overrides);
}

}  // namespace

CampaignSpec ParseCampaignSpec(const YAML::Node& block, const std::string& where) {
  if (!block || !block.IsMap())
    throw InputError(where + Line(block) +
                     ": expected a map with `vary` (and optionally `samples`), found " +
                     Describe(block));
  CampaignSpec spec;
  for (auto it = block.begin(); it != block.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : "?";
    if (k != "vary" && k != "samples") {
      std::string hint;
      for (const char* known : {"vary", "samples"})
        if (EditDistance(k, known) <= 2) hint = std::string(" (did you mean '") + known + "'?)";
      throw InputError(where + "." + k + Line(it->first) + ": unknown key" + hint +
                       "; the keys here are: vary, samples");
    }
  }
  const YAML::Node samples = block["samples"];
  if (samples) {
    const std::string s = samples.IsScalar() ? samples.Scalar() : "";
    std::uint64_t n = 0;
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (s.empty() || ec != std::errc() || ptr != s.data() + s.size() || n == 0)
      throw InputError(where + ".samples" + Line(samples) +
                       ": expected a whole number >= 1, found " + Describe(samples));
    spec.samples = n;
  }
  const YAML::Node vary = block["vary"];
  if (!vary || !vary.IsMap() || vary.size() == 0)
    throw InputError(where + ".vary" + Line(vary) +
                     ": expected a map of dotted keys to distributions (e.g. robot.mass: {uniform: "
                     "[4.0, 6.0]}), found " +
                     Describe(vary));
  CollectVaried(vary, "", where + ".vary", &spec);
  return spec;
}

void ValidateCampaignSpec(const CampaignSpec& spec, const SimConfig& base,
                          const std::string& file) {
  const YAML::Node tree = SimConfigToNode(base);
  for (const VariedKey& v : spec.vary) {
    const std::string where = file + ": campaign.vary." + v.key;
    const YAML::Node current = Lookup(tree, v.key);
    if (current) {
      const bool list = current.IsSequence();
      if (list && v.dim != static_cast<int>(current.size()))
        throw InputError(
            where + ": the config's value is a list of " + std::to_string(current.size()) +
            ", so each distribution parameter must be a list of " + std::to_string(current.size()) +
            " (e.g. {normal: [[m1, m2], [s1, s2]]}), found " +
            (v.dim ? "lists of " + std::to_string(v.dim) : std::string("a single number")));
      if (!list && current.IsScalar() && v.dim != 0)
        throw InputError(where + ": the config's value is a single value, found lists of " +
                         std::to_string(v.dim) + " in the distribution");
    }
    // Try the extreme values each distribution can reach (or its mean) on the base config.
    std::vector<std::pair<YAML::Node, std::string>> trials;
    switch (v.kind) {
      case VariedKey::Kind::kUniform: {
        std::vector<double> hi_below(v.b.size());
        for (size_t i = 0; i < v.b.size(); ++i) hi_below[i] = std::nextafter(v.b[i], v.a[i]);
        trials.push_back({ValueNode(v, v.a), v.dim ? ListText(v.a) : Cell(v.a[0])});
        trials.push_back({ValueNode(v, hi_below), v.dim ? ListText(hi_below) : Cell(hi_below[0])});
        break;
      }
      case VariedKey::Kind::kNormal:
        trials.push_back({ValueNode(v, v.a), v.dim ? ListText(v.a) : Cell(v.a[0])});
        break;
      case VariedKey::Kind::kChoice:
        for (size_t i = 0; i < v.options(); ++i) {
          if (v.dim)
            trials.push_back({ValueNode(v, v.lists[i]), ListText(v.lists[i])});
          else
            trials.push_back({YAML::Node(v.words[i]), v.words[i]});
        }
        break;
    }
    for (const auto& [value, text] : trials) {
      const Override o = MakeOverride(v, value, text, " (" + file + ")");
      ConfigFromTree(YAML::Clone(tree), base.base_dir, {o}, base.seed, file);
    }
  }
}

CampaignSpec CampaignSpecFromConfig(const SimConfig& base, const std::string& file) {
  if (base.campaign_yaml.empty())
    throw InputError(file +
                     ": campaign: expected a campaign block (campaign: {vary: {robot.mass: "
                     "{uniform: [4.0, 6.0]}}}), found none");
  YAML::Node block;
  try {
    block = YAML::Load(base.campaign_yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(file + ": campaign: not valid YAML: " + e.msg);
  }
  // The block as the config text holds it, when no --set changed it: its nodes carry the lines
  // of the file (the copy kept in the config counts lines from the block's own start).
  {
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec)) {
      try {
        const YAML::Node root = LoadYamlFile(file);
        const YAML::Node original = root["campaign"];
        YAML::Emitter out;
        out << original;
        if (original && out.c_str() == base.campaign_yaml) block = original;
      } catch (const InputError&) {
      }
    }
  }
  CampaignSpec spec = ParseCampaignSpec(block, file + ": campaign");
  ValidateCampaignSpec(spec, base, file);
  return spec;
}

std::uint64_t SampleSeed(std::uint64_t base_seed, std::uint64_t k) {
  return DeriveSeed(base_seed, k);
}

std::vector<std::string> VariedColumns(const CampaignSpec& spec) {
  std::vector<std::string> cols;
  for (const VariedKey& v : spec.vary) {
    if (v.dim == 0) cols.push_back(v.key);
    for (int i = 0; i < v.dim; ++i) cols.push_back(v.key + "[" + std::to_string(i) + "]");
  }
  return cols;
}

SampleDraw DrawSample(const CampaignSpec& spec, std::uint64_t base_seed, std::uint64_t k) {
  SampleDraw d;
  d.sample = k;
  d.seed = SampleSeed(base_seed, k);
  const std::string suffix = " (sample " + std::to_string(k) + ")";
  for (const VariedKey& v : spec.vary) {
    SplitMix64 rng(DeriveSeed(d.seed, HashKey(v.key)));
    const size_t n = v.dim ? v.dim : 1;
    if (v.kind == VariedKey::Kind::kChoice) {
      const size_t m = v.options();
      const size_t i = std::min(m - 1, static_cast<size_t>(rng.Uniform() * static_cast<double>(m)));
      if (v.dim) {
        for (double x : v.lists[i]) d.cells.push_back(Cell(x));
        d.overrides.push_back(
            MakeOverride(v, ValueNode(v, v.lists[i]), ListText(v.lists[i]), suffix));
      } else {
        d.cells.push_back(v.words[i]);
        const YAML::Node value(v.choice_numeric ? FormatNumber(std::stod(v.words[i])) : v.words[i]);
        d.overrides.push_back(MakeOverride(v, value, v.words[i], suffix));
      }
      continue;
    }
    std::vector<double> x(n);
    for (size_t i = 0; i < n; ++i) {
      if (v.kind == VariedKey::Kind::kUniform) {
        x[i] = v.a[i] + (v.b[i] - v.a[i]) * rng.Uniform();
        // Rounding can reach hi itself; the interval is [lo, hi).
        if (x[i] >= v.b[i]) x[i] = std::nextafter(v.b[i], v.a[i]);
      } else {
        x[i] = v.a[i] + v.b[i] * rng.Normal();
      }
      d.cells.push_back(Cell(x[i]));
    }
    d.overrides.push_back(
        MakeOverride(v, ValueNode(v, x), v.dim ? ListText(x) : Cell(x[0]), suffix));
  }
  return d;
}

SimConfig SampleConfig(const SimConfig& base, const CampaignSpec& spec, std::uint64_t k) {
  const SampleDraw d = DrawSample(spec, base.seed, k);
  return ConfigFromTree(SimConfigToNode(base), base.base_dir, d.overrides, d.seed,
                        "campaign sample " + std::to_string(k));
}

std::vector<SampleOutcome> RunSamples(const SimConfig& base, const CampaignSpec& spec,
                                      const std::vector<std::uint64_t>& samples,
                                      const RunSamplesOptions& options) {
  BIOTRACK_CHECK(options.threads >= 1);
  // Every sample starts from the same text of the base config; each thread parses its own copy.
  const std::string base_yaml = SimConfigToYaml(base);
  std::vector<SampleOutcome> done;
  done.reserve(samples.size());
  std::mutex mutex;
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;

  auto worker = [&]() {
    Simulator simulator;
    // Cloning a parsed tree costs a tenth of parsing the text again; each thread clones from its
    // own tree, so no YAML node is shared between threads.
    const YAML::Node tree = YAML::Load(base_yaml);
    while (!stop.load()) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (options.should_stop && options.should_stop()) stop = true;
      }
      if (stop.load()) break;
      const size_t i = next.fetch_add(1);
      if (i >= samples.size()) break;
      SampleOutcome out;
      try {
        out.draw = DrawSample(spec, base.seed, samples[i]);
        bool valid = true;
        SimConfig config;
        try {
          config = ConfigFromTree(YAML::Clone(tree), base.base_dir, out.draw.overrides,
                                  out.draw.seed, "campaign sample " + std::to_string(samples[i]));
        } catch (const InputError& e) {
          valid = false;
          out.result.status = RunStatus::kInvalidSample;
          out.result.message = e.what();
        }
        if (valid) out.result = simulator.Run(config, options.run);
        out.result.trajectory.rows.clear();
        std::lock_guard<std::mutex> lock(mutex);
        done.push_back(std::move(out));
        if (options.on_done) options.on_done(done.back());
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };

  const int threads =
      static_cast<int>(std::min<size_t>(options.threads, std::max<size_t>(samples.size(), 1)));
  if (threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  std::sort(done.begin(), done.end(), [](const SampleOutcome& a, const SampleOutcome& b) {
    return a.draw.sample < b.draw.sample;
  });
  return done;
}

}  // namespace biotrack
