#pragma once
// One Visit function per config struct. A visitor V provides:
//   Number(key, double&, Rule)      Integer(key, uint64_t&)     Pair(key, array<double,2>&, Rule)
//   Enum(key, E&, EnumNames<E>)     String(key, string&)        Points(key, vector<array<2>>&)
//   Vector(key, vector<double>&, Rule)   Covariance(key, Covariance&, int dim, bool optional)
//   Group(key, fn)   OptionalGroup(key, bool& present, fn)   List(key, vector<X>&, fn)
//   Raw(key, string& yaml)          Type() for the `type` of a block (visited first)
// The YAML reader, the YAML writer and the key list for "did you mean" are such visitors.

#include <limits>
#include <utility>
#include <vector>

#include "biotrack/config/config.h"

namespace biotrack {

/// The range rule a number must satisfy; `text` is what an error message says it must be.
struct Rule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_strict = false;
  bool hi_strict = false;
  bool allow_inf = false;
  const char* text = "a finite number";
  bool Holds(double x) const {
    if (std::isnan(x)) return false;
    if (std::isinf(x)) return allow_inf && (x > 0 ? hi == kInf : lo == -kInf);
    if (lo_strict ? !(x > lo) : !(x >= lo)) return false;
    if (hi_strict ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
};
inline Rule AnyFinite() { return {}; }
inline Rule Positive() { return {0.0, kInf, true, false, false, "a finite number > 0"}; }
inline Rule NonNegative() { return {0.0, kInf, false, false, false, "a finite number >= 0"}; }
inline Rule PositiveOrInf() { return {0.0, kInf, true, false, true, "a number > 0 or .inf"}; }
inline Rule Fraction() { return {0.0, 1.0, true, true, false, "a number in (0, 1)"}; }

template <typename E>
using EnumNames = std::vector<std::pair<const char*, E>>;

template <class V>
void Visit(V& v, RobotParams& r) {
  v.Number("mass", r.mass, Positive());
  v.Number("inertia", r.inertia, Positive());
  v.Number("half_track", r.half_track, Positive());
  v.Number("wheel_radius", r.wheel_radius, Positive());
  v.Number("torque_limit", r.torque_limit, PositiveOrInf());
  v.Pair("viscous_friction", r.viscous_friction, NonNegative());
  v.Pair("accel_bias", r.accel_bias, AnyFinite());
}

// Every key falls back to `robot:` when absent (PlantConfig::kUnset, which the writer leaves
// out).
template <class V>
void Visit(V& v, PlantConfig& p) {
  v.Number("mass", p.mass, Positive());
  v.Number("inertia", p.inertia, Positive());
  v.Number("half_track", p.half_track, Positive());
  v.Number("wheel_radius", p.wheel_radius, Positive());
  v.Number("torque_limit", p.torque_limit, PositiveOrInf());
  v.Pair("viscous_friction", p.viscous_friction, NonNegative());
  v.Pair("accel_bias", p.accel_bias, AnyFinite());
}

template <class V>
void Visit(V& v, ReferenceConfig& r) {
  using T = ReferenceConfig::Type;
  v.Enum("type", r.type,
         EnumNames<T>{{"line", T::kLine},
                      {"circle", T::kCircle},
                      {"step_path", T::kStepPath},
                      {"figure_eight", T::kFigureEight},
                      {"waypoints", T::kWaypoints},
                      {"csv", T::kCsv}});
  switch (r.type) {
    case T::kLine:
      v.Pair("start", r.start, AnyFinite());
      v.Pair("velocity", r.velocity, AnyFinite());
      break;
    case T::kCircle:
      v.Pair("center", r.center, AnyFinite());
      v.Number("radius", r.radius, Positive());
      v.Number("angular_rate", r.angular_rate, AnyFinite());
      v.Number("phase", r.phase, AnyFinite());
      break;
    case T::kStepPath: {
      using S = ReferenceConfig::StepVariant;
      v.Enum("variant", r.variant, EnumNames<S>{{"A", S::kA}, {"B", S::kB}, {"C", S::kC}});
      break;
    }
    case T::kFigureEight:
      v.Pair("center", r.center, AnyFinite());
      v.Pair("size", r.size, AnyFinite());
      v.Number("angular_rate", r.angular_rate, AnyFinite());
      v.Number("phase", r.phase, AnyFinite());
      break;
    case T::kWaypoints:
      v.Points("points", r.points);
      v.Number("speed", r.speed, Positive());
      v.Enum("end", r.end,
             EnumNames<ReferenceConfig::End>{{"stop", ReferenceConfig::End::kStop},
                                             {"continue", ReferenceConfig::End::kContinue}});
      break;
    case T::kCsv:
      v.String("file", r.file);
      break;
  }
}

template <class V>
void Visit(V& v, InitialStateConfig& s) {
  v.Number("x", s.x, AnyFinite());
  v.Number("y", s.y, AnyFinite());
  v.Number("theta", s.theta, AnyFinite());
  v.Number("v", s.v, AnyFinite());
  v.Number("omega", s.omega, AnyFinite());
}

template <class V>
void Visit(V& v, NeuronConfig& n) {
  v.Number("A", n.A, Positive());
  v.Number("B", n.B, Positive());
  v.Number("D", n.D, Positive());
}

template <class V>
void Visit(V& v, KinematicConfig& k) {
  v.Enum("law", k.law,
         EnumNames<KinematicLawType>{{"bioinspired", KinematicLawType::kBioinspired},
                                     {"backstepping", KinematicLawType::kBackstepping}});
  v.Number("k1", k.k1, Positive());
  v.Number("k2", k.k2, Positive());
  v.Number("k3", k.k3, Positive());
  v.Group("neuron1", [&](V& g) { Visit(g, k.neuron1); });
  v.Group("neuron2", [&](V& g) { Visit(g, k.neuron2); });
  v.Enum("neuron2_input", k.neuron2_input,
         EnumNames<Neuron2Input>{{"e3", Neuron2Input::kE3}, {"e2", Neuron2Input::kE2}});
  v.Number("ramp_time_constant", k.ramp_time_constant, NonNegative());
}

template <class V>
void Visit(V& v, DynamicConfig& d) {
  v.Enum("law", d.law,
         EnumNames<DynamicLawType>{{"bioinspired_smc", DynamicLawType::kBioinspiredSmc},
                                   {"smc", DynamicLawType::kSmc}});
  v.Number("k4", d.k4, Positive());
  v.Number("k5", d.k5, Positive());
  v.Group("neuron4", [&](V& g) { Visit(g, d.neuron4); });
  v.Group("neuron5", [&](V& g) { Visit(g, d.neuron5); });
  v.Number("C4", d.C4, Positive());
  v.Number("C5", d.C5, Positive());
  v.Number("phi4", d.phi4, Positive());
  v.Number("phi5", d.phi5, Positive());
}

template <class V>
void Visit(V& v, MeasurementRange& r) {
  v.Number("position", r.position, Positive());
  v.Number("heading", r.heading, Positive());
  v.Number("speed", r.speed, Positive());
  v.Number("turn_rate", r.turn_rate, Positive());
  v.Number("acceleration", r.acceleration, Positive());
  v.Number("angular_acceleration", r.angular_acceleration, Positive());
}

template <class V>
void Visit(V& v, ControllerConfig& c) {
  v.Group("kinematic", [&](V& g) { Visit(g, c.kinematic); });
  v.Group("dynamic", [&](V& g) { Visit(g, c.dynamic); });
  v.Group("measurement_range", [&](V& g) { Visit(g, c.measurement_range); });
}

template <class V>
void Visit(V& v, DisturbanceParams& d) {
  using T = DisturbanceParams::Type;
  using L = DisturbanceParams::Level;
  v.Enum("type", d.type,
         EnumNames<T>{{"none", T::kNone},
                      {"constant", T::kConstant},
                      {"sinusoid", T::kSinusoid},
                      {"step", T::kStep},
                      {"noise", T::kNoise}});
  if (d.type == T::kNone) return;
  v.Enum("level", d.level,
         EnumNames<L>{{"acceleration", L::kAcceleration}, {"wheel_torque", L::kWheelTorque}});
  switch (d.type) {
    case T::kConstant:
      v.Pair("value", d.value, AnyFinite());
      break;
    case T::kStep:
      v.Pair("value", d.value, AnyFinite());
      v.Number("at", d.at, NonNegative());
      v.Number("until", d.until, PositiveOrInf());
      break;
    case T::kSinusoid:
      v.Pair("amplitude", d.amplitude, AnyFinite());
      v.Pair("frequency", d.frequency, AnyFinite());
      v.Pair("phase", d.phase, AnyFinite());
      break;
    case T::kNoise:
      v.Pair("std_dev", d.std_dev, NonNegative());
      v.Number("bandwidth", d.bandwidth, Positive());
      break;
    case T::kNone:
      break;
  }
}

template <class V>
void Visit(V& v, SimulationConfig& s) {
  using M = SimulationConfig::Mode;
  using R = SimulationConfig::ReferenceDerivative;
  using Me = SimulationConfig::Method;
  v.Enum("mode", s.mode, EnumNames<M>{{"continuous", M::kContinuous}, {"sampled", M::kSampled}});
  v.Number("duration", s.duration, Positive());
  v.Number("sample_time", s.sample_time, Positive());
  v.Number("rtol", s.rtol, Fraction());
  v.Number("atol", s.atol, Positive());
  v.Enum("reference_derivative", s.reference_derivative,
         EnumNames<R>{{"analytic", R::kAnalytic}, {"backward_difference", R::kBackwardDifference}});
  v.Enum("method", s.method, EnumNames<Me>{{"adams", Me::kAdams}, {"bdf", Me::kBdf}});
  v.Enum("plant_integrator", s.plant_integrator,
         EnumNames<SimulationConfig::PlantIntegrator>{
             {"exact", SimulationConfig::PlantIntegrator::kExact},
             {"cvodes", SimulationConfig::PlantIntegrator::kCvodes}});
  v.Number("divergence_threshold", s.divergence_threshold, Positive());
  v.Number("max_steps_per_second", s.max_steps_per_second, PositiveOrInf());
}

template <class V>
void Visit(V& v, NoiseModelConfig& n, int dim) {
  v.Covariance("process_cov", n.process_cov, dim, false);
  v.Covariance("meas_cov", n.meas_cov, dim, false);
}

template <class V>
void Visit(V& v, NoiseConfig& n) {
  v.Group("velocity", [&](V& g) { Visit(g, n.velocity, 2); });
  v.Group("pose", [&](V& g) { Visit(g, n.pose, 3); });
}

template <class V>
void Visit(V& v, FilterConfig& f, bool velocity) {
  using T = FilterConfig::Type;
  if (velocity)
    v.Enum("type", f.type,
           EnumNames<T>{{"none", T::kNone}, {"kf", T::kKf}, {"sif", T::kSif}, {"asif", T::kAsif}});
  else
    v.Enum("type", f.type,
           EnumNames<T>{{"none", T::kNone},
                        {"ekf", T::kEkf},
                        {"ukf", T::kUkf},
                        {"esif", T::kEsif},
                        {"aesif", T::kAesif}});
  if (f.type == T::kNone) return;
  const int dim = velocity ? 2 : 3;
  v.Covariance("process_cov", f.process_cov, dim, true);
  v.Covariance("meas_cov", f.meas_cov, dim, true);
  v.Number("process_cov_scale", f.process_cov_scale, Positive());
  v.Number("meas_cov_scale", f.meas_cov_scale, Positive());
  v.Number("initial_cov_scale", f.initial_cov_scale, Positive());
  if (f.type == T::kSif || f.type == T::kEsif || f.type == T::kAsif || f.type == T::kAesif) {
    v.Number("switch_c", f.switch_c, Positive());
    v.Vector("fixed_boundary", f.fixed_boundary, Positive());
  }
  if (f.type == T::kAsif || f.type == T::kAesif)
    v.Number("post_switch_c", f.post_switch_c,
             {0.0, kInf, false, false, false, "a finite number >= 0 (0: the switch's boundary)"});
  if (!velocity) {
    using U = FilterConfig::InputUncertainty;
    v.Enum("input_uncertainty", f.input_uncertainty,
           EnumNames<U>{{"none", U::kNone}, {"velocity_filter", U::kVelocityFilter}});
  }
  if (f.type == T::kUkf) {
    v.Number("alpha", f.ukf_alpha, Positive());
    v.Number("beta", f.ukf_beta, NonNegative());
    v.Number("kappa", f.ukf_kappa, AnyFinite());
  }
}

template <class V>
void Visit(V& v, EstimationConfig& e) {
  v.Group("velocity_filter", [&](V& g) { Visit(g, e.velocity_filter, true); });
  v.Group("pose_filter", [&](V& g) { Visit(g, e.pose_filter, false); });
}

template <class V>
void Visit(V& v, FaultConfig& f) {
  using K = FaultConfig::Kind;
  v.Number("at", f.at, NonNegative());
  v.Number("until", f.until, PositiveOrInf());
  v.Enum("model", f.model,
         EnumNames<FaultConfig::Model>{{"pose", FaultConfig::Model::kPose},
                                       {"velocity", FaultConfig::Model::kVelocity}});
  // `kind` decides which of the keys below the fault has.
  v.Enum("kind", f.kind,
         EnumNames<K>{{"state_scale", K::kStateScale},
                      {"increment_scale", K::kIncrementScale},
                      {"measurement_bias", K::kMeasurementBias},
                      {"dropout", K::kDropout},
                      {"stuck", K::kStuck},
                      {"outliers", K::kOutliers}});
  switch (f.kind) {
    case K::kStateScale:
    case K::kIncrementScale:
      v.Vector("factors", f.factors, AnyFinite());
      break;
    case K::kMeasurementBias:
      v.Vector("bias", f.bias, AnyFinite());
      break;
    case K::kOutliers:
      v.Vector("size", f.size, NonNegative());
      v.Number("rate", f.rate, {0.0, 1.0, true, false, false, "a number in (0, 1]"});
      break;
    case K::kDropout:
    case K::kStuck:
      break;
  }
}

template <class V>
void Visit(V& v, SimConfig& c) {
  v.Group("robot", [&](V& g) { Visit(g, c.robot); });
  v.Group("plant", [&](V& g) { Visit(g, c.plant); });
  v.Group("reference", [&](V& g) { Visit(g, c.reference); });
  v.Group("initial_state", [&](V& g) { Visit(g, c.initial_state); });
  v.Group("controller", [&](V& g) { Visit(g, c.controller); });
  v.Group("disturbance", [&](V& g) { Visit(g, c.disturbance); });
  v.Group("simulation", [&](V& g) { Visit(g, c.simulation); });
  v.Group("noise", [&](V& g) { Visit(g, c.noise); });
  v.OptionalGroup("estimation", c.estimation.enabled, [&](V& g) { Visit(g, c.estimation); });
  v.List("faults", c.faults, [](V& g, FaultConfig& f) { Visit(g, f); });
  v.Group("verification", [&](V& g) {
    g.Number("tracking_tolerance", c.verification.tracking_tolerance, Positive());
  });
  v.Integer("seed", c.seed);
  v.Raw("campaign", c.campaign_yaml);
  v.Raw("provenance", c.provenance_yaml);
}

}  // namespace biotrack
