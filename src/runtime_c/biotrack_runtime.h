/* biotrack_runtime.h: the deployed biotrack controller behind a C99 ABI
 * (libbiotrack_runtime.so).
 *
 * The controller is the one `biotrack simulate` runs in sampled mode: velocity filter, pose
 * filter, kinematic law (CB / BB with shunting neurons), dynamic law (SMC / BSMC), torque
 * allocation and per-wheel saturation, built from a file `biotrack export` wrote (JSON, ROS 2
 * YAML or the C++ header's text). Fed the measurements a sampled simulation recorded, it
 * returns the simulation's torques bit for bit.
 *
 * Real time: create validates everything and allocates everything; step, step_desired, reset
 * and the getters allocate nothing, take no lock, throw nothing and do bounded work. Not
 * thread-safe per handle: one handle per control loop.
 *
 * Time: t in seconds on any clock that increases; the controller's own time (reference, speed
 * ramp) is t minus the t of the first accepted step after create or reset.
 *
 * Missed samples: a step more than 1.5 control periods after the last accepted one advances the
 * neurons by the elapsed time (exact for a held torque) and predicts the filters over
 * round(elapsed / period) periods, at most 10.
 */
#ifndef BIOTRACK_RUNTIME_H_
#define BIOTRACK_RUNTIME_H_

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct biotrack_controller biotrack_controller;

/* Status codes of step / step_desired. Nonzero = refused: the controller's state is exactly
   as before the call and torque[] holds the previous command (0, 0 before the first step). */
enum {
  BIOTRACK_OK = 0,
  BIOTRACK_NON_FINITE_TIME = 1,
  BIOTRACK_TIME_NOT_ADVANCING = 2, /* t <= the last accepted step's t */
  BIOTRACK_NON_FINITE_MEASUREMENT = 3,
  BIOTRACK_NON_FINITE_DESIRED = 4,
  BIOTRACK_NO_REFERENCE = 5,      /* step on a file without a reference: use step_desired */
  BIOTRACK_NON_FINITE_RESULT = 6, /* the torque, or an error, command, estimate or torque the
                                     step leaves, would not be finite or would exceed 1e150 in
                                     magnitude (a DBL_MAX "no reading"); rolled back */
  BIOTRACK_BAD_ARGUMENT = 7,      /* a null pointer (or unknown bits of step_available's
                                     available) */
  BIOTRACK_TIME_JUMP = 8,         /* t is 1000 periods or more past the last accepted step's t
                                     (a clock glitch; reset after a real pause) */
  BIOTRACK_TOO_EARLY = 9,         /* t is less than half a period past the last accepted step's
                                     (a duplicate; the previous torque holds) */
  BIOTRACK_NO_MEASUREMENT = 10,   /* step_available: the first step after create or reset
                                     lacks the pose or the velocity */
  BIOTRACK_IMPLAUSIBLE_MEASUREMENT = 11, /* beyond the file's controller.measurement_range:
                                            |x|, |y| <= position, |theta| <= heading,
                                            |v| <= speed, |omega| <= turn_rate (defaults
                                            1e6 m, 1e6 rad, 1e3 m/s, 1e3 rad/s) */
  BIOTRACK_IMPLAUSIBLE_DESIRED = 12      /* step_desired, or step_available with a desired
                                            motion: x_d, y_d, theta_d, v_d, omega_d
                                            beyond the same range, or v_d_dot, omega_d_dot
                                            beyond acceleration, angular_acceleration
                                            (defaults 1e4 m/s^2, 1e4 rad/s^2); the carried
                                            reference's motion is the file's and unchecked */
};

/* The bits of step_available's `available`. */
enum { BIOTRACK_HAVE_POSE = 1, BIOTRACK_HAVE_VELOCITY = 2 };

/* Reads and validates a deployment file. On failure returns NULL and writes the reason
   (file, key, expected, found: the same message as `biotrack export --check`) into error
   (truncated to error_size, always NUL-terminated when error_size > 0; error may be NULL). */
biotrack_controller* biotrack_controller_create(const char* deployment_file, char* error,
                                                size_t error_size);
void biotrack_controller_destroy(biotrack_controller* c);
/* Back to the state right after create (neurons 0, filters at their initial estimate). */
void biotrack_controller_reset(biotrack_controller* c);
/* The control period the gains were tuned for [s]. */
double biotrack_controller_period(const biotrack_controller* c);
/* 1 if the file carries a reference that step follows, else 0. */
int biotrack_controller_has_reference(const biotrack_controller* c);

/* measurement: x [m], y [m], theta [rad], v [m/s], omega [rad/s] as sensed;
   torque: left, right [N m]. Follows the reference the deployment file carries. */
int biotrack_controller_step(biotrack_controller* c, double t, const double measurement[5],
                             double torque[2]);
/* The same with the desired motion from a planner:
   x_d, y_d, theta_d, v_d, omega_d, v_d_dot, omega_d_dot. */
int biotrack_controller_step_desired(biotrack_controller* c, double t, const double measurement[5],
                                     const double desired[7], double torque[2]);

/* A step on which a sensor delivered no reading (a dropout): `available` has BIOTRACK_HAVE_POSE
   when measurement[0..2] holds a pose and BIOTRACK_HAVE_VELOCITY when measurement[3..4] holds a
   velocity; the entries of a missing group are not read (measurement may be NULL when
   available is 0). A missing group's filter predicts without an update; without a filter the
   value the last accepted step acted on holds. desired as in step_desired, or NULL to follow the
   carried reference. Other bits of available: BIOTRACK_BAD_ARGUMENT. */
int biotrack_controller_step_available(biotrack_controller* c, double t,
                                       const double measurement[5], int available,
                                       const double desired[7], double torque[2]);

/* What the last accepted step acted on and produced:
   x_hat, y_hat, theta_hat, v_hat, omega_hat (the filters' estimates, or the measurement),
   v_r, omega_r, e4, e5, s1, s2, s4, s5 (0 for neurons the laws do not use), e1, e2, e3
   (the tracking errors in the body frame [m, m, rad]). */
void biotrack_controller_signals(const biotrack_controller* c, double out[16]);

/* A short English text for a status code. */
const char* biotrack_status_text(int status);

/* The parameter table: every tunable number the controller uses, with its unit and the open
   or closed range it must lie in (a ROS 2 node declares and validates its parameters from it).
   A list parameter (robot.viscous_friction, robot.accel_bias: [v, omega]) is listed entry by
   entry as NAME[0], NAME[1]; the deployment file holds it as one double array NAME.
   Returns 0 and fills the outputs for index < count, nonzero past the end. */
size_t biotrack_controller_parameter_count(const biotrack_controller* c);
int biotrack_controller_parameter(const biotrack_controller* c, size_t index, const char** name,
                                  double* value, const char** unit, double* min, double* max,
                                  int* min_inclusive);

#ifdef __cplusplus
}
#endif

#endif /* BIOTRACK_RUNTIME_H_ */
