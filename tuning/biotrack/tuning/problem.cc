#include "biotrack/tuning/problem.h"
#include "biotrack/core/internal/hash.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "biotrack/config/build.h"
#include "biotrack/config/config_io.h"
#include "biotrack/core/error.h"
#include "biotrack/core/number.h"
#include "biotrack/core/random.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/tuning/internal/gains.h"
#include "biotrack/tuning/problem_schema.h"

namespace biotrack::tuning {

namespace {

std::string Describe(const YAML::Node& n) { return DescribeYamlNode(n); }

// Messages "FILE:LINE: KEY: what", as config/config_io.cc writes them.
struct Where {
  std::string file;
  std::string At(const std::string& key, const YAML::Node& n) const {
    if (n && !n.Mark().is_null())
      return file + ":" + std::to_string(n.Mark().line + 1) + ": " + key;
    return file + ": " + key;
  }
  [[noreturn]] void Fail(const std::string& key, const YAML::Node& n,
                         const std::string& what) const {
    throw InputError(At(key, n) + ": " + what);
  }
};

double Number(const Where& w, const std::string& key, const YAML::Node& n, const char* rule,
              bool (*ok)(double)) {
  double x = 0;
  if (!n.IsScalar() || !ParseNumber(n.Scalar(), &x))
    w.Fail(key, n, std::string("expected ") + rule + ", found " + Describe(n));
  if (!ok(x)) w.Fail(key, n, std::string("must be ") + rule + ", found " + Describe(n));
  return x;
}
bool NonNegativeFinite(double x) { return std::isfinite(x) && x >= 0; }
bool PositiveOrInf(double x) { return x > 0; }
bool PositiveFinite(double x) { return std::isfinite(x) && x > 0; }

void CheckKeys(const Where& w, const std::string& path, const YAML::Node& map,
               const std::vector<std::string>& known) {
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string k = it->first.IsScalar() ? it->first.Scalar() : "?";
    // yaml-cpp keeps both entries of a repeated key and lookups see only the first.
    if (!seen.insert(k).second)
      w.Fail(path.empty() ? k : path + "." + k, it->first,
             "given twice in the same map; expected each key once");
    bool found = false;
    for (const auto& kk : known) found = found || kk == k;
    if (found) continue;
    std::string hint, keys;
    int best = 3;
    for (const auto& kk : known) {
      const int d = EditDistance(k, kk);
      if (d < best) {
        best = d;
        hint = " (did you mean '" + kk + "'?)";
      }
      keys += (keys.empty() ? "" : ", ") + kk;
    }
    w.Fail(path.empty() ? k : path + "." + k, it->first,
           "unknown key" + hint + "; the keys here are: " + keys);
  }
}

std::string GainKeyList() {
  std::string s;
  for (int i = 0; i < kNumGainSlots; ++i) s += (i ? ", " : "") + std::string(GainKey(i));
  return s;
}

int GainSlot(const Where& w, const std::string& path, const YAML::Node& key_node) {
  const std::string key = key_node.Scalar();
  const int slot = GainSlotOfKey(key);
  if (slot < 0) {
    std::string hint;
    int best = 4;
    for (int i = 0; i < kNumGainSlots; ++i) {
      const int d = EditDistance(key, GainKey(i));
      if (d < best) {
        best = d;
        hint = std::string(" (did you mean '") + GainKey(i) + "'?)";
      }
    }
    w.Fail(path + "." + key, key_node,
           "not a tunable gain" + hint + "; expected one of " + GainKeyList());
  }
  return slot;
}

struct FilterParameterKey {
  const char* key;
  int filter;
  FilterKnob knob;
};
const std::vector<FilterParameterKey>& FilterParameterKeys() {
  static const std::vector<FilterParameterKey> keys = {
      {"estimation.velocity_filter.process_cov_scale", 0, FilterKnob::kProcessCovScale},
      {"estimation.velocity_filter.meas_cov_scale", 0, FilterKnob::kMeasCovScale},
      {"estimation.velocity_filter.switch_c", 0, FilterKnob::kSwitchC},
      {"estimation.velocity_filter.post_switch_c", 0, FilterKnob::kPostSwitchC},
      {"estimation.pose_filter.process_cov_scale", 1, FilterKnob::kProcessCovScale},
      {"estimation.pose_filter.meas_cov_scale", 1, FilterKnob::kMeasCovScale},
      {"estimation.pose_filter.switch_c", 1, FilterKnob::kSwitchC},
      {"estimation.pose_filter.post_switch_c", 1, FilterKnob::kPostSwitchC},
  };
  return keys;
}

// A parameter's key: a gain's slot, or a filter's knob; InputError with the nearest key.
void ParameterTarget(const Where& w, const YAML::Node& key_node, Parameter* q) {
  const std::string key = key_node.Scalar();
  q->slot = GainSlotOfKey(key);
  if (q->slot >= 0) return;
  for (const FilterParameterKey& f : FilterParameterKeys())
    if (key == f.key) {
      q->filter = f.filter;
      q->knob = f.knob;
      return;
    }
  std::string hint, all = GainKeyList();
  int best = 4;
  auto consider = [&](const std::string& k) {
    const int d = EditDistance(key, k);
    if (d < best) {
      best = d;
      hint = " (did you mean '" + k + "'?)";
    }
  };
  for (int i = 0; i < kNumGainSlots; ++i) consider(GainKey(i));
  for (const FilterParameterKey& f : FilterParameterKeys()) {
    consider(f.key);
    all += std::string(", ") + f.key;
  }
  w.Fail("parameters." + key, key_node,
         "not a tunable gain or filter parameter" + hint + "; expected one of " + all);
}

// A filter parameter's value in a config: an absent covariance scale is 1.
double CovScaleOrValue(const Parameter& q, double v) {
  const bool scale = q.knob == FilterKnob::kProcessCovScale || q.knob == FilterKnob::kMeasCovScale;
  return scale ? CovScale(v) : v;
}

// Why a filter parameter does nothing in config c ("" when it acts).
std::string FilterParameterInert(const Parameter& q, const SimConfig& c) {
  const FilterConfig& f = q.filter == 0 ? c.estimation.velocity_filter : c.estimation.pose_filter;
  const std::string name = q.filter == 0 ? "velocity_filter" : "pose_filter";
  using T = FilterConfig::Type;
  if (!c.estimation.enabled)
    return "has no estimation block (the filters run in the sampled loop with estimation)";
  if (f.type == T::kNone) return "has estimation." + name + ".type: none";
  const bool switching =
      f.type == T::kSif || f.type == T::kEsif || f.type == T::kAsif || f.type == T::kAesif;
  if (q.knob == FilterKnob::kSwitchC && !switching)
    return "runs a filter without a switch (switch_c is the SIF/ASIF/ESIF/AESIF threshold)";
  if (q.knob == FilterKnob::kSwitchC && !f.fixed_boundary.empty())
    return "gives estimation." + name + ".fixed_boundary, which replaces switch_c";
  if (q.knob == FilterKnob::kPostSwitchC && f.type != T::kAsif && f.type != T::kAesif)
    return "runs a filter without a post-switch boundary (post_switch_c is the ASIF/AESIF's)";
  return "";
}

std::string DirOf(const std::string& path) {
  const std::string d = std::filesystem::path(path).parent_path().string();
  return d.empty() ? "." : d;
}

int NoiseSeedCount(const Where& w, const std::string& path, const YAML::Node& n) {
  return static_cast<int>(Number(
      w, path.empty() ? "noise_seeds" : path + ".noise_seeds", n, "a whole number in [1, 1000]",
      [](double x) { return x >= 1 && x <= 1000 && x == std::floor(x); }));
}

void ReadVerification(const Where& w, const YAML::Node& n, VerificationSettings* v) {
  if (!n || n.IsNull()) return;
  if (!n.IsMap()) w.Fail("verification", n, "expected a map, found " + Describe(n));
  CheckKeys(w, "verification", n, ProblemKeysUnder("verification"));
  if (const YAML::Node s = n["skip"]) {
    if (!s.IsSequence())
      w.Fail("verification.skip", s, "expected a list of check names, found " + Describe(s));
    const std::vector<std::string>& names = VerificationCheckNames();
    std::string all;
    for (const std::string& c : names) all += (all.empty() ? "" : ", ") + c;
    for (size_t i = 0; i < s.size(); ++i) {
      const std::string kp = "verification.skip[" + std::to_string(i) + "]";
      if (!s[i].IsScalar() || std::find(names.begin(), names.end(), s[i].Scalar()) == names.end())
        w.Fail(kp, s[i], "expected one of " + all + ", found " + Describe(s[i]));
      v->skip.push_back(s[i].Scalar());
    }
  }
  if (const YAML::Node f = n["period_safety_factor"])
    v->period_safety_factor =
        Number(w, "verification.period_safety_factor", f, "a factor >= 1 (and finite)",
               [](double x) { return x >= 1 && std::isfinite(x); });
  if (const YAML::Node f = n["steady_tracking_share"])
    v->steady_tracking_share =
        Number(w, "verification.steady_tracking_share", f, "a share in (0, 1]",
               [](double x) { return x > 0 && x <= 1; });
}

void ReadOptimizer(const Where& w, const YAML::Node& n, OptimizerSettings* o) {
  if (!n || n.IsNull()) return;
  if (!n.IsMap()) w.Fail("optimizer", n, "expected a map, found " + Describe(n));
  CheckKeys(w, "optimizer", n, ProblemKeysUnder("optimizer"));
  if (const YAML::Node a = n["algorithm"]) {
    if (!a.IsScalar()) w.Fail("optimizer.algorithm", a, "expected a name, found " + Describe(a));
    std::string name = a.Scalar();
    if (name.rfind("NLOPT_", 0) == 0) name = name.substr(6);
    if (name != "auto") {
      // Look the name up among the valid algorithms: nlopt_algorithm_from_string returns -1 for
      // an unknown name, which is not a value of the enum it is declared to return (UBSan).
      bool known = false;
      for (int k = 0; k < NLOPT_NUM_ALGORITHMS && !known; ++k)
        known = name == nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(k));
      if (!known)
        w.Fail("optimizer.algorithm", a,
               "expected auto or an NLopt algorithm name (e.g. LD_SLSQP, LD_MMA, GN_ISRES, "
               "LN_COBYLA), found " +
                   Describe(a));
    }
    o->algorithm = name;
  }
  if (const YAML::Node m = n["max_evaluations"]) {
    // Every evaluation is kept in memory and in checkpoint.json: bound the count.
    const double v = Number(w, "optimizer.max_evaluations", m,
                            "a whole number in [1, 1000000] (every evaluation is kept in the "
                            "checkpoint)",
                            [](double x) { return x >= 1 && x <= 1e6 && x == std::floor(x); });
    o->max_evaluations = static_cast<long>(v);
  }
  if (const YAML::Node m = n["max_time"])
    o->max_time = Number(w, "optimizer.max_time", m, "a time > 0 [s] (or .inf)", PositiveOrInf);
  if (const YAML::Node m = n["seed"])
    o->seed = static_cast<std::uint64_t>(
        Number(w, "optimizer.seed", m, "a whole number >= 0",
               [](double x) { return x >= 0 && x <= 9e15 && x == std::floor(x); }));
  if (const YAML::Node m = n["global_fraction"])
    o->global_fraction = Number(w, "optimizer.global_fraction", m, "a number in [0, 1]",
                                [](double x) { return x >= 0 && x <= 1; });
  if (const YAML::Node m = n["smooth_max_sharpness"])
    o->smooth_max_sharpness = Number(w, "optimizer.smooth_max_sharpness", m, "a number >= 10",
                                     [](double x) { return std::isfinite(x) && x >= 10; });
}

// The problem's `campaign:` block (problem.h): `samples`, `statistic`, `quantile` are read here,
// `vary` by ParseCampaignSpec; every scenario's K sample configs are drawn and checked.
void ReadCampaign(const Where& w, const YAML::Node& n, TuningProblem* p) {
  if (!n || n.IsNull()) return;
  if (!n.IsMap())
    w.Fail("campaign", n,
           "expected a map {samples, statistic, quantile, vary}, found " + Describe(n));
  CheckKeys(w, "campaign", n, ProblemKeysUnder("campaign"));
  RobustSettings& r = p->robust;
  const YAML::Node samples = n["samples"];
  if (!samples)
    w.Fail("campaign.samples", n,
           "expected the number of samples K (a whole number >= 1), found none");
  r.samples =
      static_cast<int>(Number(w, "campaign.samples", samples, "a whole number in [1, 10000]",
                              [](double x) { return x >= 1 && x <= 10000 && x == std::floor(x); }));
  if (const YAML::Node st = n["statistic"]) {
    if (!st.IsScalar() || (st.Scalar() != "mean" && st.Scalar() != "quantile"))
      w.Fail("campaign.statistic", st, "expected mean or quantile, found " + Describe(st));
    r.statistic = st.Scalar() == "mean" ? RobustSettings::Statistic::kMean
                                        : RobustSettings::Statistic::kQuantile;
  }
  const YAML::Node q = n["quantile"];
  if (r.statistic == RobustSettings::Statistic::kQuantile) {
    if (!q)
      w.Fail("campaign.quantile", n,
             "expected a level q in [0, 1] with statistic: quantile, found none");
    r.quantile = Number(w, "campaign.quantile", q, "a level in [0, 1]",
                        [](double x) { return x >= 0 && x <= 1; });
  } else if (q) {
    w.Fail("campaign.quantile", q, "only with statistic: quantile (the statistic is mean)");
  }
  if (!n["vary"])
    w.Fail("campaign.vary", n, "expected a map of dotted keys to distributions, found none");
  YAML::Node block;
  block["vary"] = n["vary"];
  r.spec = ParseCampaignSpec(block, w.At("campaign", n));
  r.spec.samples = static_cast<std::uint64_t>(r.samples);
  r.enabled = true;
  for (Scenario& s : p->scenarios) {
    const std::string where = w.file + " (scenario '" + s.name + "')";
    ValidateCampaignSpec(r.spec, s.config, where);
    for (int k = 0; k < r.samples; ++k) {
      try {
        s.samples.push_back(SampleConfig(s.config, r.spec, static_cast<std::uint64_t>(k)));
      } catch (const InputError& e) {
        throw InputError(
            where + ": campaign: sample " + std::to_string(k) +
            " draws a value the config refuses (narrow the distribution): " + e.what());
      }
    }
  }
}

// The runs of s: each sample (or its config) on each of its noise seeds, sample-major.
void BuildRuns(Scenario* s, std::uint64_t (*seed)(std::uint64_t, int)) {
  s->runs.clear();
  const size_t ns = NumSamples(*s);
  for (size_t k = 0; k < ns; ++k)
    for (int j = 0; j < s->noise_seeds; ++j) {
      SimConfig c = s->samples.empty() ? s->config : s->samples[k];
      c.seed = seed(c.seed, j);
      s->runs.push_back(std::move(c));
    }
}

}  // namespace

std::uint64_t NoiseSeed(std::uint64_t seed, int j) {
  // "noise_seeds" and "rescore_seeds" as stream numbers: any fixed constants would do.
  return j == 0 ? seed
                : DeriveSeed(DeriveSeed(seed, 0x6e6f697365ULL), static_cast<std::uint64_t>(j));
}
std::uint64_t FreshSeed(std::uint64_t seed, int j) {
  return DeriveSeed(DeriveSeed(seed, 0x6672657368ULL), static_cast<std::uint64_t>(j));
}

double ToUnit(const Parameter& q, double x) {
  if (q.log_scale) return std::log(x / q.lower) / std::log(q.upper / q.lower);
  return (x - q.lower) / (q.upper - q.lower);
}
double FromUnit(const Parameter& q, double u) {
  if (q.log_scale)
    return std::min(q.upper, std::max(q.lower, q.lower * std::pow(q.upper / q.lower, u)));
  const double width = q.upper - q.lower;
  return std::min(q.lower + width, std::max(q.lower, q.lower + u * width));
}
double UnitDerivative(const Parameter& q, double x) {
  return q.log_scale ? x * std::log(q.upper / q.lower) : q.upper - q.lower;
}

std::string RunName(const Scenario& s, size_t k) {
  const size_t seeds = static_cast<size_t>(s.noise_seeds);
  std::string name = s.name;
  if (!s.samples.empty()) name += " sample " + std::to_string(k / seeds);
  if (seeds > 1) name += " seed " + std::to_string(k % seeds);
  return name;
}

bool NoisyConfig(const SimConfig& c) {
  return c.estimation.enabled || c.disturbance.type == DisturbanceParams::Type::kNoise;
}

bool Noisy(const Scenario& s) {
  for (const SimConfig& c : s.runs)
    if (NoisyConfig(c)) return true;
  return false;
}

TuningProblem WithFreshSeeds(const TuningProblem& p, int seeds) {
  BIOTRACK_CHECK(seeds >= 1);
  TuningProblem f = p;
  for (Scenario& s : f.scenarios) {
    s.noise_seeds = Noisy(s) ? seeds : 1;
    BuildRuns(&s, FreshSeed);
  }
  return f;
}

bool TuningProblem::continuous() const {
  for (const Scenario& s : scenarios)
    for (size_t k = 0; k < NumRuns(s); ++k)
      if (RunConfig(s, k).simulation.mode != SimulationConfig::Mode::kContinuous) return false;
  return true;
}

TuningProblem LoadTuningProblem(const std::string& path, const std::vector<Override>& cli) {
  const YAML::Node root = LoadYamlFile(path);
  const Where w{path};
  const std::string dir = DirOf(path);
  TuningProblem p;
  p.file = path;
  CheckKeys(w, "", root, ProblemKeysUnder(""));

  // base
  const YAML::Node base_node = root["base"];
  if (!base_node || !base_node.IsScalar())
    w.Fail("base", base_node ? base_node : root,
           "expected the path of a simulation config (relative to the problem file), found " +
               Describe(base_node));
  const std::string base_path = (std::filesystem::path(dir) / base_node.Scalar()).string();
  const YAML::Node base_yaml = [&] {
    try {
      return LoadYamlFile(base_path);
    } catch (const InputError& e) {
      throw InputError(w.At("base", base_node) + ": " + e.what());
    }
  }();
  {
    YAML::Node tree = YAML::Clone(base_yaml);
    for (const Override& o : cli) ApplyOverride(tree, o);
    p.base = ParseSimConfig(tree, base_path, DirOf(base_path), cli);
  }

  // scenarios
  const YAML::Node sc = root["scenarios"];
  if (sc && !sc.IsNull() && !sc.IsSequence())
    w.Fail("scenarios", sc, "expected a list of {name, config, set}, found " + Describe(sc));
  if (!sc || sc.IsNull() || sc.size() == 0) {
    p.scenarios.push_back({"base", p.base, {}, 0, {}});  // noise_seeds: the problem's
  } else {
    for (size_t i = 0; i < sc.size(); ++i) {
      const YAML::Node s = sc[i];
      const std::string key = "scenarios[" + std::to_string(i) + "]";
      if (!s.IsMap()) w.Fail(key, s, "expected a map {name, config, set}, found " + Describe(s));
      CheckKeys(w, key, s, ProblemKeysUnder("scenarios[]"));
      Scenario out;
      const YAML::Node name = s["name"];
      if (!name || !name.IsScalar() || name.Scalar().empty())
        w.Fail(key + ".name", name ? name : s, "expected a name, found " + Describe(name));
      out.name = name.Scalar();
      // The name becomes a file name (DIR/scenarios/NAME.yaml): no folders, no "..".
      const bool plain = out.name.size() <= 100 && out.name[0] != '.' &&
                         out.name.find_first_not_of(
                             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                             "0123456789_-.") == std::string::npos;
      if (!plain)
        w.Fail(key + ".name", name,
               "expected a plain name (letters, digits, _ - ., not starting with '.', at most "
               "100 characters; it names the file scenarios/NAME.yaml), found " +
                   Describe(name));
      for (const Scenario& other : p.scenarios)
        if (other.name == out.name)
          w.Fail(key + ".name", name, "the name '" + out.name + "' is used twice");
      std::string file = base_path;
      YAML::Node tree = YAML::Clone(base_yaml);
      if (const YAML::Node cfg = s["config"]) {
        if (!cfg.IsScalar())
          w.Fail(key + ".config", cfg, "expected a path, found " + Describe(cfg));
        file = (std::filesystem::path(dir) / cfg.Scalar()).string();
        try {
          tree = LoadYamlFile(file);
        } catch (const InputError& e) {
          throw InputError(w.At(key + ".config", cfg) + ": " + e.what());
        }
      }
      std::vector<Override> overrides;
      if (const YAML::Node set = s["set"]) {
        if (!set.IsMap())
          w.Fail(key + ".set", set, "expected a map {dotted.key: value}, found " + Describe(set));
        for (auto it = set.begin(); it != set.end(); ++it) {
          Override o;
          o.key = it->first.Scalar();
          o.value = it->second;
          o.origin = w.At(key + ".set." + o.key, it->first);
          ApplyOverride(tree, o);
          overrides.push_back(o);
        }
      }
      for (const Override& o : cli) {
        ApplyOverride(tree, o);
        overrides.push_back(o);
      }
      out.config = ParseSimConfig(tree, file, DirOf(file), overrides);
      out.noise_seeds = 0;  // the problem's, unless given
      if (const YAML::Node k = s["noise_seeds"]) out.noise_seeds = NoiseSeedCount(w, key, k);
      p.scenarios.push_back(std::move(out));
    }
  }

  // parameters
  const YAML::Node params = root["parameters"];
  if (!params || !params.IsMap() || params.size() == 0)
    w.Fail("parameters", params ? params : root,
           "expected a map {dotted.gain.key: [lower, upper]} with at least one gain, found " +
               Describe(params));
  for (auto it = params.begin(); it != params.end(); ++it) {
    Parameter q;
    q.key = it->first.Scalar();
    const std::string kp = "parameters." + q.key;
    ParameterTarget(w, it->first, &q);
    for (const Parameter& other : p.parameters)
      if (other.key == q.key) w.Fail(kp, it->first, "given twice");
    // [lower, upper], or {range: [lower, upper], scale: linear | log}
    YAML::Node b = it->second;
    q.log_scale = !q.is_gain() &&
                  (q.knob == FilterKnob::kProcessCovScale || q.knob == FilterKnob::kMeasCovScale);
    if (b.IsMap()) {
      CheckKeys(w, kp, b, {"range", "scale"});
      if (const YAML::Node scale = b["scale"]) {
        if (!scale.IsScalar() || (scale.Scalar() != "linear" && scale.Scalar() != "log"))
          w.Fail(kp + ".scale", scale, "expected linear or log, found " + Describe(scale));
        q.log_scale = scale.Scalar() == "log";
      }
      if (!b["range"])
        w.Fail(kp + ".range", b, "expected the search range [lower, upper], found none");
      b = b["range"];
    }
    if (!b.IsSequence() || b.size() != 2)
      w.Fail(kp, b,
             "expected [lower, upper] or {range: [lower, upper], scale: linear | log}, found " +
                 Describe(b));
    q.lower = Number(w, kp + "[0]", b[0], "a finite number > 0", PositiveFinite);
    q.upper = Number(w, kp + "[1]", b[1], "a finite number > 0", PositiveFinite);
    if (!(q.lower < q.upper))
      w.Fail(kp, b,
             "expected lower < upper, found [" + FormatNumber(q.lower) + ", " +
                 FormatNumber(q.upper) + "]");
    if (q.is_gain()) {
      q.base = GainField(p.base.controller, q.slot);
    } else {
      // The base config (tuned.yaml) must have the filter the parameter sets, and so must every
      // run (checked once the runs are built).
      const std::string inert = FilterParameterInert(q, p.base);
      if (!inert.empty()) w.Fail(kp, it->first, "the base config " + inert);
      q.base = CovScaleOrValue(q, FilterParameterField(p.base.estimation, q));
    }
    p.parameters.push_back(q);
  }
  if (p.parameters.size() > 29)
    w.Fail("parameters", params, "at most 29 parameters (21 gains and 8 filter parameters)");

  // ties
  if (const YAML::Node tie = root["tie"]) {
    if (!tie.IsNull() && !tie.IsMap())
      w.Fail("tie", tie, "expected a map {gain key: gain key it equals}, found " + Describe(tie));
    for (auto it = tie.begin(); it != tie.end(); ++it) {
      const std::string kp = "tie." + it->first.Scalar();
      const int slot = GainSlot(w, "tie", it->first);
      if (!it->second.IsScalar())
        w.Fail(kp, it->second, "expected the key of a parameter, found " + Describe(it->second));
      const int target = GainSlotOfKey(it->second.Scalar());
      Parameter* owner = nullptr;
      for (Parameter& q : p.parameters)
        if (q.is_gain() && q.slot == target) owner = &q;
      if (!owner)
        w.Fail(kp, it->second,
               "expected the key of one of the gain parameters, found " + Describe(it->second));
      for (const Parameter& q : p.parameters) {
        if (q.slot == slot)
          w.Fail(kp, it->first, "is a parameter itself; a tied gain cannot be searched");
        for (int t : q.tied_slots)
          if (t == slot) w.Fail(kp, it->first, "tied twice");
      }
      owner->tied_slots.push_back(slot);
    }
  }

  // objective
  const YAML::Node obj = root["objective"];
  if (!obj || !obj.IsMap())
    w.Fail("objective", obj ? obj : root,
           "expected a map {ise: {e1, e2, e3}, iae: {...}, torque_total_variation, "
           "control_energy, normalize}, found " +
               Describe(obj));
  CheckKeys(w, "objective", obj, ProblemKeysUnder("objective"));
  // A weight multiplies a metric that can itself be large (an ISE of 1e6 on a long run): past
  // 1e100 the sum overflows to inf for metrics of 1e208, and an overflowed cost cannot rank
  // gains. Below it every finite run has a finite cost.
  static const char* kWeightRule = "a weight in [0, 1e100]";
  auto Weight = [](double x) { return x >= 0 && x <= 1e100; };
  auto triple = [&](const char* name, std::array<double, 3>* out) {
    const YAML::Node n = obj[name];
    if (!n || n.IsNull()) return;
    const std::string kp = std::string("objective.") + name;
    if (!n.IsMap()) w.Fail(kp, n, "expected a map {e1: w, e2: w, e3: w}, found " + Describe(n));
    CheckKeys(w, kp, n, ProblemKeysUnder(kp));
    const char* es[3] = {"e1", "e2", "e3"};
    for (int i = 0; i < 3; ++i)
      if (const YAML::Node v = n[es[i]])
        (*out)[static_cast<size_t>(i)] = Number(w, kp + "." + es[i], v, kWeightRule, Weight);
  };
  triple("ise", &p.objective.ise);
  triple("iae", &p.objective.iae);
  if (const YAML::Node v = obj["torque_total_variation"])
    p.objective.torque_total_variation =
        Number(w, "objective.torque_total_variation", v, kWeightRule, Weight);
  if (const YAML::Node v = obj["control_energy"])
    p.objective.control_energy = Number(w, "objective.control_energy", v, kWeightRule, Weight);
  if (const YAML::Node v = obj["saturation_fraction"])
    p.objective.saturation_fraction =
        Number(w, "objective.saturation_fraction", v, kWeightRule, Weight);
  if (const YAML::Node v = obj["normalize"]) {
    if (!v.IsScalar() || (v.Scalar() != "true" && v.Scalar() != "false"))
      w.Fail("objective.normalize", v, "expected true or false, found " + Describe(v));
    p.objective.normalize = v.Scalar() == "true";
  }
  double total = p.objective.torque_total_variation + p.objective.control_energy +
                 p.objective.saturation_fraction;
  for (int i = 0; i < 3; ++i)
    total += p.objective.ise[static_cast<size_t>(i)] + p.objective.iae[static_cast<size_t>(i)];
  if (!(total > 0)) w.Fail("objective", obj, "expected at least one weight > 0, found none");

  // constraints
  auto conditions = std::make_shared<ConditionSet>();
  if (const YAML::Node c = root["constraints"]) {
    if (!c.IsNull() && !c.IsMap()) w.Fail("constraints", c, "expected a map, found " + Describe(c));
    CheckKeys(w, "constraints", c, ProblemKeysUnder("constraints"));
    if (const YAML::Node v = c["max_linear_velocity"])
      p.constraints.max_linear_velocity = Number(w, "constraints.max_linear_velocity", v,
                                                 "a speed > 0 [m/s] (or .inf)", PositiveOrInf);
    if (const YAML::Node v = c["max_angular_velocity"])
      p.constraints.max_angular_velocity = Number(w, "constraints.max_angular_velocity", v,
                                                  "a rate > 0 [rad/s] (or .inf)", PositiveOrInf);
    if (const YAML::Node v = c["max_torque"])
      p.constraints.max_torque =
          Number(w, "constraints.max_torque", v, "a torque > 0 [N m] (or .inf)", PositiveOrInf);
    if (const YAML::Node v = c["max_saturation_fraction"]) {
      p.constraints.max_saturation_fraction = Number(w, "constraints.max_saturation_fraction", v,
                                                     "a share in (0, 1]", NonNegativeFinite);
      if (!(p.constraints.max_saturation_fraction > 0) || p.constraints.max_saturation_fraction > 1)
        w.Fail(
            "constraints.max_saturation_fraction", v,
            "expected a share in (0, 1] (the constraint is relative to it), found " + Describe(v));
    }
    if (const YAML::Node v = c["disturbance_bound"]) {
      if (!v.IsSequence() || v.size() != 2)
        w.Fail("constraints.disturbance_bound", v,
               "expected [delta4, delta5] (m/s^2, rad/s^2), found " + Describe(v));
      for (int i = 0; i < 2; ++i)
        p.constraints.disturbance_bound[static_cast<size_t>(i)] =
            Number(w, "constraints.disturbance_bound[" + std::to_string(i) + "]", v[i],
                   "a bound >= 0", NonNegativeFinite);
      p.constraints.has_disturbance_bound = true;
    }
    if (const YAML::Node v = c["conditions"]) {
      if (!v.IsSequence())
        w.Fail(
            "constraints.conditions", v,
            "expected a list of expressions such as \"k4*B4 > 1.2*delta4\", found " + Describe(v));
      for (size_t i = 0; i < v.size(); ++i) {
        const std::string kp = "constraints.conditions[" + std::to_string(i) + "]";
        if (!v[i].IsScalar()) w.Fail(kp, v[i], "expected an expression, found " + Describe(v[i]));
        conditions->Add(v[i].Scalar(), w.At(kp, v[i]));
        p.constraints.conditions.push_back(v[i].Scalar());
      }
    }
  }
  p.conditions = conditions;
  // A condition that is not a number at the base gains (1/0, sqrt(-1), log(-k1)) never ranks two
  // points: name it now rather than let every evaluation call it violated (or met).
  {
    ControllerConfig c = p.base.controller;
    ApplyParameters(p, BaseParameters(p), &c);
    std::vector<double> vars;
    for (int s = 0; s < kNumGainSlots; ++s) vars.push_back(GainField(c, s));
    vars.push_back(p.constraints.disturbance_bound[0]);
    vars.push_back(p.constraints.disturbance_bound[1]);
    for (int i = 0; i < conditions->size(); ++i) {
      const double slack = conditions->Slack(i, vars);
      if (!std::isfinite(slack)) {
        const YAML::Node v = root["constraints"]["conditions"][static_cast<size_t>(i)];
        w.Fail("constraints.conditions[" + std::to_string(i) + "]", v,
               "the condition '" + p.constraints.conditions[static_cast<size_t>(i)] + "' is " +
                   FormatNumber(slack) +
                   " at the base gains (a division by zero, the root or log of a negative "
                   "number?); expected an expression that is a finite number there");
      }
    }
  }
  ReadOptimizer(w, root["optimizer"], &p.optimizer);
  ReadCampaign(w, root["campaign"], &p);
  ReadVerification(w, root["verification"], &p.verification);
  int noise_seeds = 1;
  if (const YAML::Node k = root["noise_seeds"]) noise_seeds = NoiseSeedCount(w, "", k);
  if (const YAML::Node k = root["rescore_seeds"])
    p.rescore_seeds =
        static_cast<int>(Number(w, "rescore_seeds", k, "a whole number in [0, 1000]", [](double x) {
          return x >= 0 && x <= 1000 && x == std::floor(x);
        }));
  if (root["noise_seeds"] && noise_seeds > 1) {
    bool any = false;
    for (const Scenario& s : p.scenarios) {
      any = any || NoisyConfig(s.config);
      for (const SimConfig& c : s.samples) any = any || NoisyConfig(c);
    }
    if (!any)
      w.Fail("noise_seeds", root["noise_seeds"],
             "no scenario draws noise (no estimation block, no noise disturbance): every seed "
             "would give the same runs; expected 1 or no noise_seeds");
  }
  if (p.rescore_seeds == 1)
    w.Fail("rescore_seeds", root["rescore_seeds"],
           "expected 0 (no re-score) or at least 2 fresh seeds (one has no spread to compare "
           "with), found 1");
  for (size_t i = 0; i < p.scenarios.size(); ++i) {
    Scenario& s = p.scenarios[i];
    bool noisy = NoisyConfig(s.config);
    for (const SimConfig& c : s.samples) noisy = noisy || NoisyConfig(c);
    if (!noisy && s.noise_seeds > 1)  // given for this scenario
      w.Fail("scenarios[" + std::to_string(i) + "].noise_seeds", sc[i]["noise_seeds"],
             "scenario '" + s.name +
                 "' draws no noise (no estimation block, no noise disturbance): its runs would "
                 "be identical on every seed; expected 1 or no noise_seeds");
    // A noise-free scenario runs once whatever the problem's noise_seeds.
    s.noise_seeds = !noisy ? 1 : s.noise_seeds == 0 ? noise_seeds : s.noise_seeds;
    BuildRuns(&s, NoiseSeed);
  }
  // Every run must have the filters the filter parameters set, and no campaign may vary a key
  // the search sets (the parameters would overwrite its draws).
  for (size_t j = 0; j < p.parameters.size(); ++j) {
    const Parameter& q = p.parameters[j];
    const std::string kp = "parameters." + q.key;
    if (p.robust.enabled)
      for (const auto& v : p.robust.spec.vary) {
        bool set = v.key == q.key;
        for (int t : q.tied_slots) set = set || v.key == GainKey(t);
        if (set)
          w.Fail("campaign.vary." + v.key, root["campaign"]["vary"],
                 "is set by the search (" + kp +
                     "): a campaign may not vary a tuning parameter or a gain tied to one");
      }
    if (q.is_gain()) continue;
    for (const Scenario& s : p.scenarios)
      for (size_t k = 0; k < NumRuns(s); ++k)
        if (const std::string why = FilterParameterInert(q, RunConfig(s, k)); !why.empty())
          w.Fail(kp, params, "'" + RunName(s, k) + "' " + why);
  }

  // Every corner of the box must give a valid config, so no evaluation can fail validation.
  for (int corner = 0; corner < 2; ++corner) {
    std::vector<double> x;
    for (const Parameter& q : p.parameters) x.push_back(corner ? q.upper : q.lower);
    for (const Scenario& s : p.scenarios)
      for (size_t k = 0; k < NumRuns(s); ++k) {
        SimConfig c = RunConfig(s, k);
        ApplyParameters(p, x, &c);
        try {
          ValidateSimConfig(&c, path);
        } catch (const InputError& e) {
          w.Fail("parameters", params,
                 std::string("the ") + (corner ? "upper" : "lower") +
                     " bounds give an invalid config for '" + RunName(s, k) + "': " + e.what());
        }
      }
  }

  std::uint64_t h = Fnv1a(ReadFile(path));
  for (const Scenario& s : p.scenarios)
    for (size_t k = 0; k < NumRuns(s); ++k)
      h = Fnv1a(
          s.name + "\n" + SimConfigToYaml(RunConfig(s, k)) + InputFilesDigest(RunConfig(s, k)), h);
  p.hash = Hex16(h);
  return p;
}

const std::vector<std::string>& VerificationCheckNames() {
  static const std::vector<std::string> names = {
      "deployed_margins", "corners", "control_period", "tracking", "steady_tracking", "lyapunov"};
  return names;
}

bool VerificationSettings::Skips(const std::string& check) const {
  return std::find(skip.begin(), skip.end(), check) != skip.end();
}

std::vector<double> BaseParameters(const TuningProblem& p) {
  std::vector<double> x;
  for (const Parameter& q : p.parameters) x.push_back(std::min(q.upper, std::max(q.lower, q.base)));
  return x;
}

void ApplyParameters(const TuningProblem& p, const std::vector<double>& x, ControllerConfig* c) {
  for (size_t j = 0; j < p.parameters.size(); ++j) {
    const Parameter& q = p.parameters[j];
    if (!q.is_gain()) continue;
    GainField(*c, q.slot) = x[j];
    for (int t : q.tied_slots) GainField(*c, t) = x[j];
  }
}

void ApplyParameters(const TuningProblem& p, const std::vector<double>& x, SimConfig* c) {
  ApplyParameters(p, x, &c->controller);
  for (size_t j = 0; j < p.parameters.size(); ++j)
    if (!p.parameters[j].is_gain()) FilterParameterField(c->estimation, p.parameters[j]) = x[j];
}

double& FilterParameterField(EstimationConfig& e, const Parameter& q) {
  BIOTRACK_CHECK(q.filter == 0 || q.filter == 1);
  FilterConfig& f = q.filter == 0 ? e.velocity_filter : e.pose_filter;
  switch (q.knob) {
    case FilterKnob::kProcessCovScale:
      return f.process_cov_scale;
    case FilterKnob::kMeasCovScale:
      return f.meas_cov_scale;
    case FilterKnob::kSwitchC:
      return f.switch_c;
    case FilterKnob::kPostSwitchC:
      return f.post_switch_c;
  }
  BIOTRACK_CHECK(false);
  return f.switch_c;
}

SimConfig TunedConfig(const TuningProblem& p, const std::vector<double>& x) {
  SimConfig c = p.base;
  ApplyParameters(p, x, &c);
  ValidateSimConfig(&c, p.file);
  return c;
}

namespace {
// A JSON value for a message: its text, cut short.
std::string Shown(const nlohmann::json& j) {
  const std::string s = j.dump();
  return s.size() <= 80 ? s : s.substr(0, 77) + "...";
}
}  // namespace

namespace {

// A point's key, checked before its value (the messages name the first fault in that order):
// its index among the problem's parameters.
size_t ParameterIndexOf(const TuningProblem& p, const std::string& key, const std::string& what) {
  for (size_t k = 0; k < p.parameters.size(); ++k)
    if (p.parameters[k].key == key) return k;
  std::string keys;
  for (const Parameter& q : p.parameters) keys += (keys.empty() ? "" : ", ") + q.key;
  throw InputError(what + ": " + key + ": not a parameter of " + p.file + "; expected one of " +
                   keys);
}

// Values outside the search box are accepted (central differences at a bound step over it);
// every gain must stay a finite number > 0, as the config reader requires. `shown`: the value as
// the caller wrote it.
void CheckParameterValue(double v, const std::string& key, const std::string& shown,
                         const std::string& what) {
  if (!(std::isfinite(v) && v > 0))
    throw InputError(what + ": " + key + ": must be a finite number > 0, found " + shown);
}

}  // namespace

std::vector<double> ParametersFromJson(const TuningProblem& p, const std::string& text) {
  nlohmann::json j;
  std::string repeated;  // a key of the top-level object given twice (the parser keeps one)
  std::set<std::string> seen_keys;
  try {
    j = nlohmann::json::parse(
        text, [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
          if (depth == 1 && event == nlohmann::json::parse_event_t::key && parsed.is_string() &&
              !seen_keys.insert(parsed.get<std::string>()).second && repeated.empty())
            repeated = parsed.get<std::string>();
          return true;
        });
  } catch (const nlohmann::json::exception& e) {
    // Without the library's own tag ("[json.exception.parse_error.101] ").
    std::string what = e.what();
    const auto tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    throw InputError("--params: not valid JSON: " + what);
  }
  if (!j.is_object())
    throw InputError("--params: expected a JSON object {\"dotted.key\": value}, found " + Shown(j));
  if (!repeated.empty())
    throw InputError("--params: " + repeated + ": given twice; expected each key once");
  std::vector<double> x;  // unnamed parameters keep the base config's values, even out of bounds
  for (const Parameter& q : p.parameters) x.push_back(q.base);
  for (auto it = j.begin(); it != j.end(); ++it) {
    const size_t idx = ParameterIndexOf(p, it.key(), "--params");
    if (!it.value().is_number())
      throw InputError("--params: " + it.key() + ": expected a number, found " + Shown(it.value()));
    const double v = it.value().get<double>();
    CheckParameterValue(v, it.key(), it.value().dump(), "--params");
    x[idx] = v;
  }
  return x;
}

std::vector<double> ParametersFromValues(const TuningProblem& p,
                                         const std::vector<std::pair<std::string, double>>& values,
                                         const std::string& what) {
  std::vector<double> x;  // as ParametersFromJson
  for (const Parameter& q : p.parameters) x.push_back(q.base);
  std::set<std::string> seen;
  for (const auto& [key, v] : values) {
    if (!seen.insert(key).second)
      throw InputError(what + ": " + key + ": given twice; expected each key once");
    const size_t idx = ParameterIndexOf(p, key, what);
    CheckParameterValue(v, key, FormatNumber(v), what);
    x[idx] = v;
  }
  return x;
}

}  // namespace biotrack::tuning
