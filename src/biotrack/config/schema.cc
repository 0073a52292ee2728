#include "biotrack/config/schema.h"

#include <cmath>
#include <map>
#include <regex>
#include <set>

#include "biotrack/config/config_io.h"
#include "biotrack/config/internal/visit.h"
#include "biotrack/runtime/parameter_table.h"

namespace biotrack {

namespace {

std::string NumberText(double x) {
  if (std::isnan(x)) return "";
  return FormatNumber(x);
}

std::string RangeText(const Rule& r) { return r.text; }

// Collects the keys a Visit function reads. A block with a `type` enum is visited once per type
// value, so the keys of every variant are listed, with the types they belong to.
class Collector {
 public:
  Collector(std::string path, std::vector<SchemaEntry>* out, int force_type)
      : path_(std::move(path)), out_(out), force_type_(force_type) {}

  std::string Key(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  void Add(const char* key, std::string type, std::string def, std::string range) {
    SchemaEntry e;
    e.key = Key(key);
    e.type = std::move(type);
    e.default_value = std::move(def);
    e.range = std::move(range);
    out_->push_back(std::move(e));
  }

  void Number(const char* key, double& f, const Rule& r) {
    Add(key, "number", NumberText(f), RangeText(r));
  }
  void Integer(const char* key, std::uint64_t& f) {
    Add(key, "whole number", std::to_string(f), "0 .. 2^64-1");
  }
  void Pair(const char* key, std::array<double, 2>& f, const Rule& r) {
    const bool unset = std::isnan(f[0]) && std::isnan(f[1]);  // plant: falls back to robot:
    Add(key, "[number, number]",
        unset ? "" : "[" + NumberText(f[0]) + ", " + NumberText(f[1]) + "]",
        std::string("each ") + r.text);
  }
  void Vector(const char* key, std::vector<double>& f, const Rule& r) {
    std::string d;
    for (double x : f) d += (d.empty() ? "" : ", ") + NumberText(x);
    Add(key, "list of numbers", f.empty() ? "" : "[" + d + "]", std::string("each ") + r.text);
  }
  void Points(const char* key, std::vector<std::array<double, 2>>&) {
    Add(key, "list of [x, y]", "", "at least 2 points, finite, no repeated neighbour");
  }
  void String(const char* key, std::string& f) {
    Add(key, "string", f.empty() ? "" : f, "a file path");
  }
  template <typename E>
  void Enum(const char* key, E& field, const EnumNames<E>& names) {
    std::string options, def;
    for (const auto& [text, value] : names) {
      options += (options.empty() ? "" : " | ") + std::string(text);
      if (value == field) def = text;
    }
    Add(key, "one of " + options, def, "");
    // `type` (of a block) and `kind` (of a list item) choose which other keys exist.
    if (std::string(key) == "type" || std::string(key) == "kind") {
      variant_key_ = key;
      type_names_.clear();
      for (const auto& nv : names) type_names_.push_back(nv.first);
      if (force_type_ >= 0 && force_type_ < static_cast<int>(names.size()))
        field = names[static_cast<size_t>(force_type_)].second;
    }
  }
  void Covariance(const char* key, biotrack::Covariance& m, int dim, bool optional) {
    std::string d;
    if (m.size() == 0) {
      d = optional ? "the truth in `noise`" : "";
    } else {
      for (int i = 0; i < m.rows(); ++i) d += (i ? ", " : "") + NumberText(m(i, i));
      d = "[" + d + "]";
    }
    Add(key,
        std::to_string(dim) + " variances, or " + std::to_string(dim) + " rows of " +
            std::to_string(dim),
        d, "variances > 0; a full matrix symmetric positive definite");
  }
  template <typename Fn>
  void Group(const char* key, Fn&& fn) {
    Variants(Key(key), fn);
  }
  template <typename Fn>
  void OptionalGroup(const char* key, bool&, Fn&& fn) {
    Group(key, fn);
  }
  template <typename X, typename Fn>
  void List(const char* key, std::vector<X>&, Fn&& fn) {
    Add(key, "list of maps", "[]", "");
    Variants(Key(key) + "[]", [&](Collector& sub) {
      X item;
      fn(sub, item);
    });
  }
  void Raw(const char* key, std::string&) { Add(key, "map", "", ""); }

 private:
  // The keys `fn` visits under `path`, once per value of its variant key (`type` or `kind`)
  // when it has one; a key read by every variant applies always.
  template <typename Fn>
  void Variants(const std::string& path, Fn&& fn) {
    std::vector<SchemaEntry> first;
    Collector probe(path, &first, -1);
    fn(probe);
    if (probe.type_names_.empty()) {
      out_->insert(out_->end(), first.begin(), first.end());
      return;
    }
    // One pass per variant; a key read by every variant applies always.
    const std::vector<std::string> types = probe.type_names_;
    std::vector<std::string> order;
    std::map<std::string, SchemaEntry> entry;
    std::map<std::string, std::vector<std::string>> in;
    for (size_t i = 0; i < types.size(); ++i) {
      std::vector<SchemaEntry> pass;
      Collector sub(path, &pass, static_cast<int>(i));
      fn(sub);
      for (SchemaEntry& e : pass) {
        if (!entry.count(e.key)) {
          order.push_back(e.key);
          entry[e.key] = e;
        }
        in[e.key].push_back(types[i]);
      }
    }
    const std::string variant_key = path + "." + probe.variant_key_;
    for (const SchemaEntry& e : first)
      if (e.key == variant_key) entry[e.key] = e;  // the default, not the last forced
    for (const std::string& k : order) {
      SchemaEntry e = entry[k];
      if (in[k].size() != types.size()) {
        std::string w;
        for (const auto& t : in[k]) w += (w.empty() ? "" : ", ") + t;
        e.when = probe.variant_key_ + ": " + w;
      }
      out_->push_back(e);
    }
  }

  std::string path_;
  std::vector<SchemaEntry>* out_;
  int force_type_;
  std::vector<std::string> type_names_;
  std::string variant_key_ = "type";
};

struct Doc {
  const char* unit;
  const char* meaning;
  const char* symbol;
};

// What each key means, beyond the deployed parameters (runtime/parameter_table.h: the robot, the
// gains and the neurons). Keys repeated per filter are documented by pattern below.
const std::map<std::string, Doc>& Docs() {
  static const std::map<std::string, Doc> docs = {
      {"plant.mass",
       {"kg", "the real robot's mass (absent: robot.mass; robot: stays the controller's model)",
        "m"}},
      {"plant.inertia", {"kg m^2", "the real robot's inertia (absent: robot.inertia)", "I"}},
      {"plant.half_track", {"m", "the real robot's half track (absent: robot.half_track)", "l"}},
      {"plant.wheel_radius",
       {"m", "the real robot's wheel radius (absent: robot.wheel_radius)", "r"}},
      {"plant.torque_limit",
       {"N m",
        "the real wheels' torque saturation, applied after the controller's own "
        "(absent: robot.torque_limit)",
        "tau_max"}},
      {"plant.viscous_friction",
       {"1/s",
        "the real robot's viscous friction [b_v, b_w]: v' = ... - b_v v, w' = ... - b_w w "
        "(absent: robot.viscous_friction)",
        "b_v, b_w"}},
      {"plant.accel_bias",
       {"m/s^2, rad/s^2",
        "the real robot's constant acceleration bias [d_v, d_w]: v' = ... + d_v (absent: "
        "robot.accel_bias)",
        "d_v, d_w"}},
      {"reference.type", {"", "the path the robot tracks", ""}},
      {"reference.start", {"m", "line: position at t = 0", "(x_d(0), y_d(0))"}},
      {"reference.velocity", {"m/s", "line: constant velocity (nonzero)", "(xdot_d, ydot_d)"}},
      {"reference.center", {"m", "centre of the circle or the figure eight", ""}},
      {"reference.radius", {"m", "circle radius", "R"}},
      {"reference.angular_rate",
       {"rad/s",
        "circle: x_d = c_x + R cos(w t + phase); figure eight: x_d = c_x + a_x sin(w t + "
        "phase), y_d = c_y + a_y sin(2 (w t + phase)) (nonzero)",
        "w"}},
      {"reference.phase", {"rad", "phase of the circle or figure eight at t = 0", ""}},
      {"reference.size", {"m", "figure eight: amplitudes [a_x, a_y]", ""}},
      {"reference.variant",
       {"",
        "step path: what follows the 8 s lateral step to y = 3 (C, the default: x = 2 + t, the "
        "tracking error (0, 1) the paper's text states; A: x = 11 + t, its printed formula, a "
        "(9, 1) jump; B: x = 11 + (t - 8), a (1, 1) jump; docs/theory.md 6.1)",
        ""}},
      {"reference.points", {"m", "waypoints: the points a smooth curve passes through", ""}},
      {"reference.speed", {"m/s", "waypoints: speed along the curve", "v_d"}},
      {"reference.end",
       {"",
        "waypoints: after the last point, `stop` (decelerate smoothly to rest on it) or "
        "`continue` (drive on along the last tangent); a run longer than the path warns",
        ""}},
      {"reference.file",
       {"", "csv: a file with columns t,x,y (relative to the config), interpolated smoothly", ""}},
      {"initial_state.x", {"m", "initial position x", "x(0)"}},
      {"initial_state.y", {"m", "initial position y", "y(0)"}},
      {"initial_state.theta", {"rad", "initial heading", "theta(0)"}},
      {"initial_state.v", {"m/s", "initial linear velocity", "v(0)"}},
      {"initial_state.omega", {"rad/s", "initial angular velocity", "omega(0)"}},
      {"controller.kinematic.law",
       {"", "kinematic law: bioinspired backstepping (BB) or conventional backstepping (CB)",
        "BB / CB"}},
      {"controller.kinematic.neuron2_input",
       {"",
        "the error neuron 2 is driven by: e3 (the project's default) or e2 (eq. 47 as "
        "printed, which breaks V1; claim C4)",
        ""}},
      {"controller.dynamic.law",
       {"", "torque law: bioinspired sliding mode (BSMC) or conventional sliding mode (SMC)",
        "BSMC / SMC"}},
      {"disturbance.type",
       {"", "the disturbance added to the velocity dynamics (a sin(f t + phase) for sinusoid)",
        "(delta_v, delta_w)"}},
      {"disturbance.level",
       {"",
        "acceleration: added to (v', w') directly; wheel_torque: wheel torques converted "
        "through Mbar^-1 Bbar",
        ""}},
      {"disturbance.value",
       {"m/s^2, rad/s^2 (N m at wheel_torque)", "constant or step value (linear, angular)", ""}},
      {"disturbance.at", {"s", "step: onset time", ""}},
      {"disturbance.until",
       {"s", "step: end time, back to 0 from then (.inf: the step stays)", ""}},
      {"disturbance.amplitude", {"m/s^2, rad/s^2", "sinusoid amplitude", "a"}},
      {"disturbance.frequency", {"rad/s", "sinusoid angular frequency", "f"}},
      {"disturbance.phase", {"rad", "sinusoid phase", ""}},
      {"disturbance.std_dev", {"m/s^2, rad/s^2", "noise: standard deviation", ""}},
      {"disturbance.bandwidth", {"rad/s", "noise: bandwidth of the band-limited noise", ""}},
      {"simulation.mode",
       {"",
        "continuous: one ODE for plant and controller; sampled: the controller every "
        "sample_time with the torque held (needed for estimation)",
        ""}},
      {"simulation.duration", {"s", "simulated time (<= 1e6 s)", ""}},
      {"simulation.sample_time",
       {"s",
        "control period (sampled) and output grid (both); duration must be a whole "
        "number of it",
        "T"}},
      {"simulation.rtol", {"", "CVODES relative tolerance (>= 1e-14)", ""}},
      {"simulation.atol", {"", "CVODES absolute tolerance", ""}},
      {"simulation.reference_derivative",
       {"",
        "analytic reference derivatives, or backward differences on the samples (sampled "
        "only; reproduces the paper's CB torque spikes)",
        ""}},
      {"simulation.method", {"", "CVODES linear multistep method", ""}},
      {"simulation.plant_integrator",
       {"", "sampled mode: the plant over a held sample in closed form (exact) or by CVODES", ""}},
      {"simulation.divergence_threshold",
       {"",
        "a run whose state leaves this bound ends with status diverged (so does a sampled "
        "run's beyond controller.measurement_range)",
        ""}},
      {"simulation.max_steps_per_second",
       {"1/s",
        "continuous mode (default 10000): a run that has taken more integrator steps than this per "
        "simulated "
        "second (over at least one second; 100 more for each restart at a breakpoint) ends with "
        "status integrator_failed (checked at every output time and within one), as a loop "
        "stiff far beyond a robot's time scales (a plant, gain or noise far out of range) or "
        "one whose right-hand side switches at nearly every step (a sliding-mode phi far below "
        "1) would otherwise run for minutes; the message names the last step's length and the "
        "state with the largest error; the shipped continuous configs need at most 178; .inf "
        "never stops a run",
        ""}},
      {"noise.velocity.process_cov",
       {"(m/s)^2, (rad/s)^2", "process noise added to (v, omega) every sample",
        "W (the paper's R)"}},
      {"noise.velocity.meas_cov",
       {"(m/s)^2, (rad/s)^2", "measurement noise on (v, omega)", "N (the paper's Q)"}},
      {"noise.pose.process_cov",
       {"m^2, m^2, rad^2", "process noise added to (x, y, theta) every sample",
        "W (the paper's R)"}},
      {"noise.pose.meas_cov",
       {"m^2, m^2, rad^2", "measurement noise on (x, y, theta)", "N (the paper's Q)"}},
      {"faults",
       {"",
        "faults of the filters' models (they change what a filter assumes, never the plant) "
        "and of the sensors (what the sampled loop measures)",
        ""}},
      {"faults[].at", {"s", "time the fault starts", ""}},
      {"faults[].until",
       {"s", "time the fault ends: active for samples at <= t < until (.inf: never ends)", ""}},
      {"faults[].model",
       {"",
        "which filter's model the fault changes (model faults) or which sensor fails "
        "(measurement faults): pose (x, y, theta) or velocity (v, omega)",
        ""}},
      {"faults[].kind",
       {"",
        "state_scale: the state is scaled (eq. 79 as printed); increment_scale: the per-sample "
        "increment is scaled; measurement_bias: the sensor adds `bias`; dropout: no "
        "measurement (the filters predict only, the logs' *_meas cells are nan); stuck: the "
        "sensor repeats its last reading before `at`; outliers: with probability `rate` per "
        "sample each component gets a spike of +-size (random sign)",
        ""}},
      {"faults[].factors", {"", "scale factors, one per state (3 pose, 2 velocity)", "F"}},
      {"faults[].bias",
       {"m, m, rad (pose); m/s, rad/s (velocity)",
        "added to the measurement, one per component (3 pose, 2 velocity)", ""}},
      {"faults[].size",
       {"m, m, rad (pose); m/s, rad/s (velocity)",
        "spike magnitude, one per component (3 pose, 2 velocity)", ""}},
      {"faults[].rate", {"", "probability of a spike per sample (seeded by `seed`)", ""}},
      {"verification.tracking_tolerance",
       {"m",
        "largest position error over the last quarter of the run that counts as tracking "
        "(verify's loop scope: the run under each corner of the disturbance bound)",
        ""}},
      {"seed", {"", "seed of every random draw of the run (noise)", ""}},
      {"campaign",
       {"", "Monte Carlo spread (see the campaign block below); ignored by simulate", ""}},
      {"provenance",
       {"", "written by tune: tool version, problem hash, costs; carried through unchanged", ""}},
  };
  return docs;
}

bool FromPattern(const std::string& key, Doc* d) {
  static const std::regex filter(R"(estimation\.(velocity|pose)_filter\.([a-z_]+))");
  static std::set<std::string> storage;  // keeps the composed texts alive
  std::smatch m;
  if (std::regex_match(key, m, filter)) {
    const bool vel = m[1] == "velocity";
    const std::string f = m[2];
    const std::string state = vel ? "(v, omega)" : "(x, y, theta)";
    std::string meaning, symbol;
    if (f == "type")
      meaning = vel ? "velocity filter: KF, SIF, ASIF (or none: the measurement passes through)"
                    : "pose filter: EKF, UKF, ESIF, AESIF (or none)";
    else if (f == "process_cov")
      meaning = "process covariance the filter assumes on " + state,
      symbol = "Q (the paper's R: it names the process noise R)";
    else if (f == "meas_cov")
      meaning = "measurement covariance the filter assumes on " + state,
      symbol = "R (the paper's Q: it names the measurement noise Q)";
    else if (f == "process_cov_scale")
      meaning =
          "multiplier of process_cov: the filter assumes Q = scale * process_cov (a "
          "tuning parameter)";
    else if (f == "meas_cov_scale")
      meaning =
          "multiplier of meas_cov: the filter assumes R = scale * meas_cov (a tuning "
          "parameter)";
    else if (f == "initial_cov_scale")
      meaning = "initial covariance P0 = scale * Q (Q = process_cov_scale * process_cov)",
      symbol = "P0";
    else if (f == "switch_c")
      meaning =
          "SIF/ASIF switch: an innovation beyond c of its standard deviations; fixed "
          "boundary c sqrt(S_ii) / K_ss (3.09: the paper's 5 sqrt(N) at W = N)",
      symbol = "c";
    else if (f == "fixed_boundary")
      meaning = "the fixed boundary per channel (overrides switch_c)", symbol = "delta_fix";
    else if (f == "post_switch_c")
      meaning =
          "ASIF/AESIF: the SIF boundary after a switch is post_switch_c sqrt(S_ii), an innovation "
          "of that many standard deviations; 0: the switch's boundary, the paper's filter with a "
          "continuous gain (what a deployment file without the key means)",
      symbol = "c_sw";
    else if (f == "input_uncertainty")
      meaning =
          "pose filter: its input (v_hat, omega_hat) carries the velocity filter's covariance "
          "into the prediction, P^- += B P_v B^T with B = d p / d (v, omega) (velocity_filter; "
          "without a velocity filter there is no P_v and the input, the measured velocity, is "
          "taken as exact), or is taken as exact (none, the paper's EKF; what deployment files "
          "without the key mean)";
    else if (f == "alpha")
      meaning = "UKF sigma-point spread", symbol = "alpha";
    else if (f == "beta")
      meaning = "UKF prior-distribution weight (2 for Gaussian)", symbol = "beta";
    else if (f == "kappa")
      meaning = "UKF secondary scaling", symbol = "kappa";
    else
      return false;
    d->unit = "";
    d->meaning = storage.insert(meaning).first->c_str();
    d->symbol = storage.insert(symbol).first->c_str();
    return true;
  }
  return false;
}

std::string Cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

}  // namespace

bool DocumentSimConfigKey(SchemaEntry* e) {
  Doc d{};
  const auto it = Docs().find(e->key);
  if (const runtime::ParameterInfo* p = runtime::FindParameter(e->key))
    d = {p->unit, p->meaning, p->symbol};  // a deployed parameter: the one table's words
  else if (it != Docs().end())
    d = it->second;
  else if (!FromPattern(e->key, &d))
    return false;
  e->unit = d.unit;
  e->meaning = d.meaning;
  e->symbol = d.symbol;
  return true;
}

std::vector<SchemaEntry> SimConfigSchema() {
  std::vector<SchemaEntry> out;
  SimConfig c;
  Collector v("", &out, -1);
  Visit(v, c);
  for (SchemaEntry& e : out) {
    if (e.key == "controller.kinematic.ramp_time_constant")
      e.default_value = "0.5 (bioinspired), 0 (backstepping)";
    if (e.key == "reference.points" || e.key == "reference.file") e.default_value = "(required)";
    const auto ends_with = [&](const char* leaf) {
      const std::string l = std::string(".") + leaf;
      return e.key.size() > l.size() && e.key.compare(e.key.size() - l.size(), l.size(), l) == 0;
    };
    if (e.key.rfind("estimation.", 0) == 0 && ends_with("switch_c"))
      e.default_value = "4 (asif, aesif), 3.09 (sif, esif)";
    if (e.key.rfind("estimation.", 0) == 0 && ends_with("post_switch_c")) e.default_value = "4";
    if (e.key.rfind("estimation.", 0) == 0 && ends_with("_cov_scale") &&
        !ends_with("initial_cov_scale"))
      e.default_value = "1";
    DocumentSimConfigKey(&e);
  }
  return out;
}

std::vector<SchemaEntry> CampaignBlockSchema() {
  auto entry = [](const char* key, const char* type, const char* def, const char* range,
                  const char* meaning) {
    SchemaEntry e;
    e.key = key;
    e.type = type;
    e.default_value = def;
    e.range = range;
    e.meaning = meaning;
    return e;
  };
  return {
      entry("campaign.samples", "whole number", "", "1 .. 1e9",
            "number of samples N when --samples is not given"),
      entry("campaign.vary", "map {dotted.key: distribution}", "", "",
            "what varies from sample to sample; any numeric (or list) key of the config; sample "
            "k's values depend only on (seed, k)"),
      entry("campaign.vary.KEY.uniform", "[lo, hi] or [[lo...], [hi...]]", "", "lo < hi",
            "uniform on [lo, hi); a list key takes one bound list per side"),
      entry("campaign.vary.KEY.normal", "[mean, sd] or [[mean...], [sd...]]", "", "sd >= 0",
            "normal with that mean and standard deviation"),
      entry("campaign.vary.KEY.choice", "list of values (or of equal-length number lists)", "",
            "at least one", "one of the options, equally likely"),
  };
}

std::string SchemaMarkdown(const std::string& heading, const std::string& intro,
                           const std::vector<SchemaEntry>& entries) {
  std::string s = "## " + heading + "\n\n" + intro + "\n\n";
  s += "| key | type | default | allowed | unit | meaning | paper |\n";
  s += "|---|---|---|---|---|---|---|\n";
  for (const SchemaEntry& e : entries) {
    std::string meaning = e.meaning.empty() ? "(undocumented)" : e.meaning;
    if (!e.when.empty()) meaning = "[" + e.when + "] " + meaning;
    s += "| `" + Cell(e.key) + "` | " + Cell(e.type) + " | " +
         (e.default_value.empty() ? "" : "`" + Cell(e.default_value) + "`") + " | " +
         Cell(e.range) + " | " + Cell(e.unit) + " | " + Cell(meaning) + " | " + Cell(e.symbol) +
         " |\n";
  }
  return s + "\n";
}

}  // namespace biotrack
