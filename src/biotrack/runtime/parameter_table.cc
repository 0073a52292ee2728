#include "biotrack/runtime/parameter_table.h"

#include <cmath>
#include <cstdio>

namespace biotrack::runtime {

std::vector<ParameterEntry> ParameterTable(const ControllerParams& params) {
  const ControllerParams* p = &params;
  std::vector<ParameterEntry> t;
  auto add = [&](const std::string& name, const double* v, const char* unit, double min = 0,
                 bool inclusive = false, double max = std::numeric_limits<double>::infinity()) {
    t.push_back({name, v, unit, min, inclusive, max});
  };
  add("robot.mass", &p->robot.mass, "kg");
  add("robot.inertia", &p->robot.inertia, "kg m^2");
  add("robot.half_track", &p->robot.half_track, "m");
  add("robot.wheel_radius", &p->robot.wheel_radius, "m");
  add("robot.torque_limit", &p->robot.torque_limit, "N m (inf = none)");
  add("sample_time", &p->sample_time, "s");
  const ControllerGains<double>& g = p->gains;
  add("controller.kinematic.k1", &g.kinematic.k1, "1/s");
  add("controller.kinematic.k2", &g.kinematic.k2, "1/s");
  add("controller.kinematic.k3", &g.kinematic.k3, "rad/m^2");
  add("controller.kinematic.ramp_time_constant", &p->structure.ramp_time_constant, "s", 0, true,
      std::numeric_limits<double>::max());
  auto neuron = [&](const std::string& key, const NeuronGains<double>* n) {
    add(key + ".A", &n->A, "1/s");
    add(key + ".B", &n->B, "input units");
    add(key + ".D", &n->D, "input units");
  };
  if (p->structure.kinematic == KinematicLawType::kBioinspired) {
    neuron("controller.kinematic.neuron1", &g.kinematic.neuron1);
    neuron("controller.kinematic.neuron2", &g.kinematic.neuron2);
  }
  if (p->structure.dynamic == DynamicLawType::kBioinspiredSmc) {
    add("controller.dynamic.k4", &g.dynamic.k4, "1/s");
    add("controller.dynamic.k5", &g.dynamic.k5, "1/s");
    neuron("controller.dynamic.neuron4", &g.dynamic.neuron4);
    neuron("controller.dynamic.neuron5", &g.dynamic.neuron5);
  } else {
    add("controller.dynamic.C4", &g.dynamic.C4, "m/s^2");
    add("controller.dynamic.C5", &g.dynamic.C5, "rad/s^2");
    add("controller.dynamic.phi4", &g.dynamic.phi4, "m/s");
    add("controller.dynamic.phi5", &g.dynamic.phi5, "rad/s");
  }
  return t;
}

std::string CheckParameterTable(const std::vector<ParameterEntry>& table) {
  for (const ParameterEntry& e : table) {
    const double x = *e.value;
    const bool ok = !std::isnan(x) && (e.min_inclusive ? x >= e.min : x > e.min) && x <= e.max;
    if (ok) continue;
    char buf[160];
    std::snprintf(buf, sizeof buf, " = %.17g: must be %s %.17g%s", x, e.min_inclusive ? ">=" : ">",
                  e.min, std::isinf(e.max) ? "" : " and finite");
    return e.name + buf;
  }
  return "";
}

}  // namespace biotrack::runtime
