#pragma once
// The controller from the C++ header `biotrack export --format header` writes, with nothing but
// the compiled struct: ControllerParamsFromHeader(my_node::kParameters). The struct's fields are
// read by name (those the header has), turned into the deployment's parameter tree and then
// applied and validated as a file would be, with the same messages.
//
//   #include "gains.h"                       // the generated header
//   #include "biotrack/deploy/from_header.h"
//   biotrack::runtime::Controller c(biotrack::ControllerParamsFromHeader(tracker::kParameters));

#include <array>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>

#include "biotrack/deploy/load.h"

namespace biotrack {
namespace header_detail {

inline ParamValue Value(double x) {
  ParamValue v;
  v.type = ParamValue::Type::kDouble;
  v.d = x;
  return v;
}
inline ParamValue Value(bool b) {
  ParamValue v;
  v.type = ParamValue::Type::kBool;
  v.b = b;
  return v;
}
inline ParamValue Value(std::int64_t i) {
  ParamValue v;
  v.type = ParamValue::Type::kInteger;
  v.i = i;
  return v;
}
inline ParamValue Value(const char* s) {
  ParamValue v;
  v.type = ParamValue::Type::kString;
  v.s = s ? s : "";
  return v;
}
template <size_t N>
ParamValue Value(const std::array<double, N>& a) {
  ParamValue v;
  v.type = ParamValue::Type::kDoubleList;
  v.doubles.assign(a.begin(), a.end());
  return v;
}
template <size_t N>
ParamValue Value(const std::array<const char*, N>& a) {
  ParamValue v;
  v.type = ParamValue::Type::kStringList;
  for (const char* s : a) v.strings.push_back(s);
  return v;
}
inline void Put(ParamValue* group, const char* key, ParamValue v) {
  if (group->type != ParamValue::Type::kGroup) *group = ParamValue{};
  group->children.push_back({key, std::move(v)});
}

// One detector and one copier per field name the header can have.
#define BIOTRACK_HEADER_LEAF(name)                                                                \
  template <class T, class = void>                                                                \
  struct Has_##name : std::false_type {};                                                         \
  template <class T>                                                                              \
  struct Has_##name<T, std::void_t<decltype(std::declval<const T&>().name)>> : std::true_type {}; \
  template <class G>                                                                              \
  void Leaf_##name(ParamValue* out, const G& g) {                                                 \
    if constexpr (Has_##name<G>::value) Put(out, #name, Value(g.name));                           \
  }
#define BIOTRACK_HEADER_GROUP(name, body)                                         \
  template <class T, class = void>                                                \
  struct HasGroup_##name : std::false_type {};                                    \
  template <class T>                                                              \
  struct HasGroup_##name<T, std::void_t<decltype(std::declval<const T&>().name)>> \
      : std::true_type {};                                                        \
  template <class G>                                                              \
  void Group_##name(ParamValue* out, const G& parent) {                           \
    if constexpr (HasGroup_##name<G>::value) {                                    \
      ParamValue group;                                                           \
      const auto& g = parent.name;                                                \
      body;                                                                       \
      Put(out, #name, std::move(group));                                          \
    }                                                                             \
  }

BIOTRACK_HEADER_LEAF(mass)
BIOTRACK_HEADER_LEAF(inertia)
BIOTRACK_HEADER_LEAF(half_track)
BIOTRACK_HEADER_LEAF(wheel_radius)
BIOTRACK_HEADER_LEAF(torque_limit)
BIOTRACK_HEADER_LEAF(law)
BIOTRACK_HEADER_LEAF(k1)
BIOTRACK_HEADER_LEAF(k2)
BIOTRACK_HEADER_LEAF(k3)
BIOTRACK_HEADER_LEAF(k4)
BIOTRACK_HEADER_LEAF(k5)
BIOTRACK_HEADER_LEAF(A)
BIOTRACK_HEADER_LEAF(B)
BIOTRACK_HEADER_LEAF(D)
BIOTRACK_HEADER_LEAF(C4)
BIOTRACK_HEADER_LEAF(C5)
BIOTRACK_HEADER_LEAF(phi4)
BIOTRACK_HEADER_LEAF(phi5)
BIOTRACK_HEADER_LEAF(neuron2_input)
BIOTRACK_HEADER_LEAF(ramp_time_constant)
BIOTRACK_HEADER_LEAF(sample_time)
BIOTRACK_HEADER_LEAF(reference_derivative)
BIOTRACK_HEADER_LEAF(type)
BIOTRACK_HEADER_LEAF(start)
BIOTRACK_HEADER_LEAF(velocity)
BIOTRACK_HEADER_LEAF(center)
BIOTRACK_HEADER_LEAF(radius)
BIOTRACK_HEADER_LEAF(angular_rate)
BIOTRACK_HEADER_LEAF(phase)
BIOTRACK_HEADER_LEAF(size)
BIOTRACK_HEADER_LEAF(variant)
BIOTRACK_HEADER_LEAF(points)
BIOTRACK_HEADER_LEAF(speed)
BIOTRACK_HEADER_LEAF(file)
BIOTRACK_HEADER_LEAF(x)
BIOTRACK_HEADER_LEAF(y)
BIOTRACK_HEADER_LEAF(theta)
BIOTRACK_HEADER_LEAF(v)
BIOTRACK_HEADER_LEAF(omega)
BIOTRACK_HEADER_LEAF(process_cov)
BIOTRACK_HEADER_LEAF(meas_cov)
BIOTRACK_HEADER_LEAF(initial_cov_scale)
BIOTRACK_HEADER_LEAF(switch_c)
BIOTRACK_HEADER_LEAF(fixed_boundary)
BIOTRACK_HEADER_LEAF(post_switch_c)
BIOTRACK_HEADER_LEAF(input_uncertainty)
BIOTRACK_HEADER_LEAF(ukf_alpha)
BIOTRACK_HEADER_LEAF(ukf_beta)
BIOTRACK_HEADER_LEAF(ukf_kappa)
BIOTRACK_HEADER_LEAF(viscous_friction)
BIOTRACK_HEADER_LEAF(accel_bias)
BIOTRACK_HEADER_LEAF(position)
BIOTRACK_HEADER_LEAF(heading)
BIOTRACK_HEADER_LEAF(turn_rate)
BIOTRACK_HEADER_LEAF(acceleration)
BIOTRACK_HEADER_LEAF(angular_acceleration)

#define BIOTRACK_NEURON \
  Leaf_A(&group, g);    \
  Leaf_B(&group, g);    \
  Leaf_D(&group, g)
BIOTRACK_HEADER_GROUP(neuron1, BIOTRACK_NEURON)
BIOTRACK_HEADER_GROUP(neuron2, BIOTRACK_NEURON)
BIOTRACK_HEADER_GROUP(neuron4, BIOTRACK_NEURON)
BIOTRACK_HEADER_GROUP(neuron5, BIOTRACK_NEURON)
#undef BIOTRACK_NEURON
BIOTRACK_HEADER_GROUP(robot, Leaf_mass(&group, g); Leaf_inertia(&group, g);
                      Leaf_half_track(&group, g); Leaf_wheel_radius(&group, g);
                      Leaf_torque_limit(&group, g); Leaf_viscous_friction(&group, g);
                      Leaf_accel_bias(&group, g))
BIOTRACK_HEADER_GROUP(kinematic, Leaf_law(&group, g); Leaf_k1(&group, g); Leaf_k2(&group, g);
                      Leaf_k3(&group, g); Group_neuron1(&group, g); Group_neuron2(&group, g);
                      Leaf_neuron2_input(&group, g); Leaf_ramp_time_constant(&group, g))
BIOTRACK_HEADER_GROUP(dynamic, Leaf_law(&group, g); Leaf_k4(&group, g); Leaf_k5(&group, g);
                      Group_neuron4(&group, g); Group_neuron5(&group, g); Leaf_C4(&group, g);
                      Leaf_C5(&group, g); Leaf_phi4(&group, g); Leaf_phi5(&group, g))
BIOTRACK_HEADER_GROUP(measurement_range, Leaf_position(&group, g); Leaf_heading(&group, g);
                      Leaf_speed(&group, g); Leaf_turn_rate(&group, g);
                      Leaf_acceleration(&group, g); Leaf_angular_acceleration(&group, g))
BIOTRACK_HEADER_GROUP(controller, Group_kinematic(&group, g); Group_dynamic(&group, g);
                      Group_measurement_range(&group, g))
BIOTRACK_HEADER_GROUP(reference, Leaf_type(&group, g); Leaf_start(&group, g);
                      Leaf_velocity(&group, g); Leaf_center(&group, g); Leaf_radius(&group, g);
                      Leaf_angular_rate(&group, g); Leaf_phase(&group, g); Leaf_size(&group, g);
                      Leaf_variant(&group, g); Leaf_points(&group, g); Leaf_speed(&group, g);
                      Leaf_file(&group, g))
BIOTRACK_HEADER_GROUP(initial_state, Leaf_x(&group, g); Leaf_y(&group, g); Leaf_theta(&group, g);
                      Leaf_v(&group, g); Leaf_omega(&group, g))
#define BIOTRACK_FILTER              \
  Leaf_type(&group, g);              \
  Leaf_process_cov(&group, g);       \
  Leaf_meas_cov(&group, g);          \
  Leaf_initial_cov_scale(&group, g); \
  Leaf_switch_c(&group, g);          \
  Leaf_fixed_boundary(&group, g);    \
  Leaf_post_switch_c(&group, g);     \
  Leaf_input_uncertainty(&group, g); \
  Leaf_ukf_alpha(&group, g);         \
  Leaf_ukf_beta(&group, g);          \
  Leaf_ukf_kappa(&group, g)
BIOTRACK_HEADER_GROUP(velocity_filter, BIOTRACK_FILTER)
BIOTRACK_HEADER_GROUP(pose_filter, BIOTRACK_FILTER)
#undef BIOTRACK_FILTER
BIOTRACK_HEADER_GROUP(estimation, Group_velocity_filter(&group, g); Group_pose_filter(&group, g))

#undef BIOTRACK_HEADER_LEAF
#undef BIOTRACK_HEADER_GROUP

}  // namespace header_detail

/// The controller parameters of a generated header's Parameters struct (InputError if bad).
template <class Parameters>
runtime::ControllerParams ControllerParamsFromHeader(const Parameters& p,
                                                     const std::string& name = "Parameters") {
  using namespace header_detail;
  DeploymentFile d;
  d.format = ExportFormat::kHeader;
  d.file = name;
  d.parameters.type = ParamValue::Type::kGroup;
  Group_robot(&d.parameters, p);
  Group_controller(&d.parameters, p);
  Leaf_sample_time(&d.parameters, p);
  Leaf_reference_derivative(&d.parameters, p);
  Group_reference(&d.parameters, p);
  Group_initial_state(&d.parameters, p);
  Group_estimation(&d.parameters, p);
  return ControllerParamsFromDeployment(d);
}

}  // namespace biotrack
