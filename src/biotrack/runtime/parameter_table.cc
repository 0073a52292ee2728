#include "biotrack/runtime/parameter_table.h"

#include <cmath>
#include <cstdio>
#include <deque>

#include "biotrack/core/error.h"

namespace biotrack::runtime {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using U = ParameterUse;

ParameterInfo Positive(const char* key, const char* symbol, const char* unit, const char* meaning,
                       U use = U::kAlways, int slot = -1) {
  return {key, symbol, unit, meaning, 0.0, false, false, use, slot};
}

std::vector<ParameterInfo> MakeTable() {
  std::vector<ParameterInfo> t = {
      Positive("robot.mass", "m", "kg", "robot mass"),
      Positive("robot.inertia", "I", "kg m^2", "moment of inertia about the vertical axis"),
      Positive("robot.half_track", "l", "m", "half the distance between the wheels"),
      Positive("robot.wheel_radius", "r", "m", "wheel radius"),
      {"robot.torque_limit", "tau_max", "N m", "per-wheel torque saturation (.inf = none)", 0.0,
       false, true, U::kAlways, -1},
      {"robot.viscous_friction", "b_v, b_w", "1/s",
       "viscous friction of the forward speed and the turn rate the controller compensates "
       "(v' = ... - b_v v); the velocity filter's model has it",
       0.0, true, false, U::kAlways, -1, 2},
      {"robot.accel_bias", "d_v, d_w", "m/s^2, rad/s^2",
       "known constant acceleration bias the controller compensates (v' = ... + d_v: a slope, "
       "a pulling cable); the velocity filter's model has it",
       -kInf, true, false, U::kAlways, -1, 2},
      Positive("sample_time", "T", "s", "control period"),
      Positive("controller.kinematic.k1", "k1", "1/s", "gain on e1 (CB) or s1 (BB) in v_r",
               U::kAlways, 0),
      Positive("controller.kinematic.k2", "k2", "1/s", "gain on e3 (CB) or s2 (BB) in w_r",
               U::kAlways, 1),
      Positive("controller.kinematic.k3", "k3", "rad/m^2", "gain on v_c e2 sinc(e3) in w_r",
               U::kAlways, 2),
      {"controller.kinematic.ramp_time_constant", "tau_r", "s",
       "time constant of the initial ramp of the desired speed (0 = none); default 0.5 for "
       "bioinspired, 0 for backstepping",
       0.0, true, false, U::kAlways, -1},
  };
  // The neurons: s1 on e1, s2 on e3 (or e2), s4 on e4, s5 on e5.
  struct Neuron {
    const char* group;
    const char* index;
    const char* input;
    const char* unit;
    U use;
    int slot;
  };
  auto neuron = [&](const Neuron& n) {
    static std::deque<std::string> texts;  // the composed keys and texts, alive for the table
    for (int i = 0; i < 3; ++i) {
      const char* leaf = i == 0 ? "A" : i == 1 ? "B" : "D";
      texts.push_back(std::string("controller.") + n.group + ".neuron" + n.index + "." + leaf);
      const char* key = texts.back().c_str();
      texts.push_back(std::string(leaf) + n.index);
      const char* symbol = texts.back().c_str();
      texts.push_back(std::string("shunting neuron ") + n.index + " (on " + n.input + "): " +
                      (i == 0   ? "passive decay rate"
                       : i == 1 ? "upper bound (the output stays in (-D, B))"
                                : "lower bound (the output stays in (-D, B))"));
      const char* meaning = texts.back().c_str();
      t.push_back(Positive(key, symbol, i == 0 ? "1/s" : n.unit, meaning, n.use, n.slot + i));
    }
  };
  neuron({"kinematic", "1", "e1", "m", U::kBioinspiredKinematic, 3});
  neuron({"kinematic", "2", "e3, or e2 with neuron2_input: e2", "rad (m on e2)",
          U::kBioinspiredKinematic, 6});
  t.push_back(Positive("controller.dynamic.k4", "k4", "1/s",
                       "BSMC gain on s4; k4 min(B4, D4) is the velocity margin [m/s^2]",
                       U::kBioinspiredSmc, 9));
  t.push_back(Positive("controller.dynamic.k5", "k5", "1/s",
                       "BSMC gain on s5; k5 min(B5, D5) is the angular margin [rad/s^2]",
                       U::kBioinspiredSmc, 10));
  neuron({"dynamic", "4", "e4", "m/s", U::kBioinspiredSmc, 11});
  neuron({"dynamic", "5", "e5", "rad/s", U::kBioinspiredSmc, 14});
  t.push_back(Positive("controller.dynamic.C4", "C4", "m/s^2", "SMC switching gain, linear channel",
                       U::kSmc, 17));
  t.push_back(Positive("controller.dynamic.C5", "C5", "rad/s^2",
                       "SMC switching gain, angular channel", U::kSmc, 18));
  t.push_back(Positive("controller.dynamic.phi4", "phi4", "m/s", "SMC boundary-layer width on e4",
                       U::kSmc, 19));
  t.push_back(Positive("controller.dynamic.phi5", "phi5", "rad/s", "SMC boundary-layer width on e5",
                       U::kSmc, 20));
  // What the controller takes for a reading (control/laws.h, MeasurementRange).
  t.push_back(Positive("controller.measurement_range.position", "", "m",
                       "largest |x|, |y| taken as a measurement or desired pose; beyond it a "
                       "step is refused (status 11, 12)"));
  t.push_back(Positive("controller.measurement_range.heading", "", "rad",
                       "largest |theta| taken as a measurement (a simulation's is unwrapped) or "
                       "desired heading"));
  t.push_back(Positive("controller.measurement_range.speed", "", "m/s",
                       "largest |v| taken as a measurement or desired speed"));
  t.push_back(Positive("controller.measurement_range.turn_rate", "", "rad/s",
                       "largest |omega| taken as a measurement or desired turn rate"));
  t.push_back(Positive("controller.measurement_range.acceleration", "", "m/s^2",
                       "largest |v'| taken in a given desired motion"));
  t.push_back(Positive("controller.measurement_range.angular_acceleration", "", "rad/s^2",
                       "largest |omega'| taken in a given desired motion"));
  return t;
}

// The field of a parameter that is not a gain (entry `index` of a list parameter).
const double* NonGainField(const ControllerParams& p, const std::string& key, int index) {
  if (key == "robot.viscous_friction") return &p.robot.viscous_friction[index];
  if (key == "robot.accel_bias") return &p.robot.accel_bias[index];
  if (key == "robot.mass") return &p.robot.mass;
  if (key == "robot.inertia") return &p.robot.inertia;
  if (key == "robot.half_track") return &p.robot.half_track;
  if (key == "robot.wheel_radius") return &p.robot.wheel_radius;
  if (key == "robot.torque_limit") return &p.robot.torque_limit;
  if (key == "sample_time") return &p.sample_time;
  if (key == "controller.kinematic.ramp_time_constant") return &p.structure.ramp_time_constant;
  if (key == "controller.measurement_range.position") return &p.measurement_range.position;
  if (key == "controller.measurement_range.heading") return &p.measurement_range.heading;
  if (key == "controller.measurement_range.speed") return &p.measurement_range.speed;
  if (key == "controller.measurement_range.turn_rate") return &p.measurement_range.turn_rate;
  if (key == "controller.measurement_range.acceleration") return &p.measurement_range.acceleration;
  if (key == "controller.measurement_range.angular_acceleration")
    return &p.measurement_range.angular_acceleration;
  BIOTRACK_CHECK(false);
  return nullptr;
}

bool Uses(const ControllerParams& p, ParameterUse use) {
  switch (use) {
    case U::kAlways:
      return true;
    case U::kBioinspiredKinematic:
      return p.structure.kinematic == KinematicLawType::kBioinspired;
    case U::kBioinspiredSmc:
      return p.structure.dynamic == DynamicLawType::kBioinspiredSmc;
    case U::kSmc:
      return p.structure.dynamic != DynamicLawType::kBioinspiredSmc;
  }
  return true;
}

}  // namespace

const std::vector<ParameterInfo>& DeployedParameters() {
  static const std::vector<ParameterInfo> table = MakeTable();
  return table;
}

const ParameterInfo* FindParameter(const std::string& key) {
  for (const ParameterInfo& p : DeployedParameters())
    if (key == p.key) return &p;
  return nullptr;
}

const ParameterInfo& GainParameter(int slot) {
  BIOTRACK_CHECK(slot >= 0 && slot < kNumGainSlots);
  for (const ParameterInfo& p : DeployedParameters())
    if (p.gain_slot == slot) return p;
  BIOTRACK_CHECK(false);
  return DeployedParameters().front();
}

std::string Describe(const ParameterInfo& p) {
  return *p.unit ? std::string(p.meaning) + " [" + p.unit + "]" : std::string(p.meaning);
}

std::vector<ParameterEntry> ParameterTable(const ControllerParams& p) {
  std::vector<ParameterEntry> t;
  for (const ParameterInfo& info : DeployedParameters()) {
    if (!Uses(p, info.use)) continue;
    for (int i = 0; i < info.size; ++i) {
      const double* v =
          info.gain_slot >= 0 ? &GainOf(p.gains, info.gain_slot) : NonGainField(p, info.key, i);
      const std::string name =
          info.size == 1 ? info.key : std::string(info.key) + "[" + std::to_string(i) + "]";
      t.push_back({name, v, info.unit, info.min, info.min_inclusive,
                   info.inf_allowed ? kInf : std::numeric_limits<double>::max(), &info});
    }
  }
  return t;
}

std::string CheckParameterTable(const std::vector<ParameterEntry>& table) {
  for (const ParameterEntry& e : table) {
    const double x = *e.value;
    const bool ok =
        !std::isnan(x) && x != -kInf && (e.min_inclusive ? x >= e.min : x > e.min) && x <= e.max;
    if (ok) continue;
    char buf[160];
    const bool finite = std::isfinite(e.max);
    if (!std::isfinite(e.min)) {
      std::snprintf(buf, sizeof buf, " = %.17g: must be a finite number", x);
      return e.name + buf;
    }
    std::snprintf(buf, sizeof buf, " = %.17g: must be %s%s %.17g%s", x,
                  finite ? "a finite number " : "", e.min_inclusive ? ">=" : ">", e.min,
                  finite ? "" : " (inf = none)");
    return e.name + buf;
  }
  return "";
}

}  // namespace biotrack::runtime
