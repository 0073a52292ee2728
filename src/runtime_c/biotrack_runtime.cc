// The C ABI over biotrack::runtime::Controller. No exception crosses it: create catches
// everything and reports it in the caller's buffer; the step path throws nothing to begin with.

#include "biotrack_runtime.h"

#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "biotrack/deploy/load.h"
#include "biotrack/runtime/controller.h"
#include "biotrack/runtime/parameter_table.h"

#define BIOTRACK_API extern "C" __attribute__((visibility("default")))

struct biotrack_controller {
  std::unique_ptr<biotrack::runtime::Controller> controller;
  std::vector<biotrack::runtime::ParameterEntry> table;  ///< into the controller's own model
};

namespace {

void WriteError(char* error, size_t size, const std::string& text) {
  if (!error || size == 0) return;
  const size_t n = text.size() < size - 1 ? text.size() : size - 1;
  std::memcpy(error, text.data(), n);
  error[n] = '\0';
}

int Finish(biotrack::runtime::Status s, const biotrack::WheelTorques<double>& tau,
           double torque[2]) {
  torque[0] = tau.left;
  torque[1] = tau.right;
  return static_cast<int>(s);
}

}  // namespace

BIOTRACK_API biotrack_controller* biotrack_controller_create(const char* deployment_file,
                                                             char* error, size_t error_size) {
  WriteError(error, error_size, "");
  if (!deployment_file) {
    WriteError(error, error_size, "biotrack_controller_create: deployment_file is NULL");
    return nullptr;
  }
  try {
    auto c = std::make_unique<biotrack_controller>();
    c->controller = std::make_unique<biotrack::runtime::Controller>(
        biotrack::LoadControllerParams(deployment_file));
    c->table = biotrack::runtime::ParameterTable(c->controller->params());
    return c.release();
  } catch (const std::bad_alloc&) {
    WriteError(error, error_size, std::string(deployment_file) + ": out of memory");
  } catch (const std::exception& e) {
    WriteError(error, error_size, e.what());
  } catch (...) {
    WriteError(error, error_size, std::string(deployment_file) + ": unknown error");
  }
  return nullptr;
}

BIOTRACK_API void biotrack_controller_destroy(biotrack_controller* c) { delete c; }

BIOTRACK_API void biotrack_controller_reset(biotrack_controller* c) {
  if (!c) return;
  c->controller->Reset();
}

BIOTRACK_API double biotrack_controller_period(const biotrack_controller* c) {
  return c ? c->controller->period() : 0.0;
}

BIOTRACK_API int biotrack_controller_has_reference(const biotrack_controller* c) {
  return c && c->controller->has_reference() ? 1 : 0;
}

BIOTRACK_API int biotrack_controller_step(biotrack_controller* c, double t,
                                          const double measurement[5], double torque[2]) {
  if (!c || !measurement || !torque) return BIOTRACK_BAD_ARGUMENT;
  const biotrack::runtime::Measurement z{{measurement[0], measurement[1], measurement[2]},
                                         {measurement[3], measurement[4]}};
  biotrack::WheelTorques<double> tau;
  const auto s = c->controller->Step(t, z, &tau);
  return Finish(s, tau, torque);
}

BIOTRACK_API int biotrack_controller_step_available(biotrack_controller* c, double t,
                                                    const double measurement[5], int available,
                                                    const double desired[7], double torque[2]) {
  if (!c || !torque || (available & ~(BIOTRACK_HAVE_POSE | BIOTRACK_HAVE_VELOCITY)) != 0 ||
      (!measurement && available != 0))
    return BIOTRACK_BAD_ARGUMENT;
  biotrack::runtime::Measurement z;
  z.has_pose = (available & BIOTRACK_HAVE_POSE) != 0;
  z.has_velocity = (available & BIOTRACK_HAVE_VELOCITY) != 0;
  if (z.has_pose) z.pose = {measurement[0], measurement[1], measurement[2]};
  if (z.has_velocity) z.velocity = {measurement[3], measurement[4]};
  biotrack::WheelTorques<double> tau;
  if (!desired) return Finish(c->controller->Step(t, z, &tau), tau, torque);
  biotrack::DesiredMotion d;
  d.x = desired[0];
  d.y = desired[1];
  d.theta = desired[2];
  d.v = desired[3];
  d.omega = desired[4];
  d.v_dot = desired[5];
  d.omega_dot = desired[6];
  return Finish(c->controller->StepDesired(t, z, d, &tau), tau, torque);
}

BIOTRACK_API int biotrack_controller_step_desired(biotrack_controller* c, double t,
                                                  const double measurement[5],
                                                  const double desired[7], double torque[2]) {
  if (!desired) return BIOTRACK_BAD_ARGUMENT;
  return biotrack_controller_step_available(
      c, t, measurement, BIOTRACK_HAVE_POSE | BIOTRACK_HAVE_VELOCITY, desired, torque);
}

BIOTRACK_API void biotrack_controller_signals(const biotrack_controller* c, double out[16]) {
  if (!c || !out) return;
  const biotrack::runtime::Controller& k = *c->controller;
  const biotrack::runtime::Measurement e = k.estimate();
  const auto& s = k.signals();
  const double v[16] = {e.pose.x,  e.pose.y,      e.pose.theta, e.velocity.v, e.velocity.omega,
                        s.kin.v_r, s.kin.omega_r, s.e4,         s.e5,         k.s1(),
                        k.s2(),    k.s4(),        k.s5(),       s.e.e1,       s.e.e2,
                        s.e.e3};
  std::memcpy(out, v, sizeof v);
}

BIOTRACK_API const char* biotrack_status_text(int status) {
  if (status == BIOTRACK_BAD_ARGUMENT) return "refused: a null pointer argument";
  if (status < 0 || status > BIOTRACK_IMPLAUSIBLE_DESIRED) return "unknown status";
  return biotrack::runtime::StatusText(static_cast<biotrack::runtime::Status>(status));
}

BIOTRACK_API size_t biotrack_controller_parameter_count(const biotrack_controller* c) {
  return c ? c->table.size() : 0;
}

BIOTRACK_API int biotrack_controller_parameter(const biotrack_controller* c, size_t index,
                                               const char** name, double* value, const char** unit,
                                               double* min, double* max, int* min_inclusive) {
  if (!c || index >= c->table.size()) return 1;
  const biotrack::runtime::ParameterEntry& e = c->table[index];
  if (name) *name = e.name.c_str();
  if (value) *value = *e.value;
  if (unit) *unit = e.unit.c_str();
  if (min) *min = e.min;
  if (max) *max = e.max;
  if (min_inclusive) *min_inclusive = e.min_inclusive ? 1 : 0;
  return 0;
}
