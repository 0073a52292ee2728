/* Drives a simulated differential-drive robot with an exported biotrack controller through the
 * C ABI (libbiotrack_runtime.so), following the reference the deployment file carries.
 *   drive_c DEPLOYMENT_FILE [SECONDS]
 * The plant is the controller's own model (mass, inertia, wheel geometry, viscous friction and
 * acceleration bias read from the parameter table), integrated with 20 Euler sub-steps per
 * control period; a real robot
 * replaces plant_advance() with its sensors and motor drivers. Prints the final tracking error
 * and exits 0 when it is below 0.1 m, 1 on an error, 2 if the robot did not converge. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "biotrack_runtime.h"

typedef struct {
  double m, inertia, l, r;
  double b_v, b_w, d_v, d_w; /* viscous friction [1/s], acceleration bias */
  double x, y, theta, v, omega;
} plant;

static double parameter(const biotrack_controller* c, const char* wanted) {
  size_t n = biotrack_controller_parameter_count(c);
  for (size_t i = 0; i < n; ++i) {
    const char* name;
    double value;
    if (biotrack_controller_parameter(c, i, &name, &value, NULL, NULL, NULL, NULL) == 0 &&
        strcmp(name, wanted) == 0)
      return value;
  }
  return NAN;
}

/* Torques held over dt: v' = (tau_l + tau_r) / (m r) - b_v v + d_v,
 * omega' = l (tau_r - tau_l) / (I r) - b_w omega + d_w. */
static void plant_advance(plant* p, const double tau[2], double dt) {
  const int substeps = 20;
  const double h = dt / substeps;
  for (int i = 0; i < substeps; ++i) {
    p->v += h * ((tau[0] + tau[1]) / (p->m * p->r) - p->b_v * p->v + p->d_v);
    p->omega += h * (p->l * (tau[1] - tau[0]) / (p->inertia * p->r) - p->b_w * p->omega + p->d_w);
    p->x += h * p->v * cos(p->theta);
    p->y += h * p->v * sin(p->theta);
    p->theta += h * p->omega;
  }
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s DEPLOYMENT_FILE [SECONDS]\n", argv[0]);
    return 1;
  }
  char error[1024];
  biotrack_controller* c = biotrack_controller_create(argv[1], error, sizeof error);
  if (!c) {
    fprintf(stderr, "%s\n", error);
    return 1;
  }
  if (!biotrack_controller_has_reference(c)) {
    fprintf(stderr, "%s: carries no reference; export it from a config with one\n", argv[1]);
    biotrack_controller_destroy(c);
    return 1;
  }
  const double seconds = argc > 2 ? atof(argv[2]) : 20.0;
  const double dt = biotrack_controller_period(c);
  plant p = {parameter(c, "robot.mass"),
             parameter(c, "robot.inertia"),
             parameter(c, "robot.half_track"),
             parameter(c, "robot.wheel_radius"),
             parameter(c, "robot.viscous_friction[0]"),
             parameter(c, "robot.viscous_friction[1]"),
             parameter(c, "robot.accel_bias[0]"),
             parameter(c, "robot.accel_bias[1]"),
             0,
             0,
             0,
             0,
             0};
  double tau[2] = {0, 0}, signals[16];
  const long steps = (long)(seconds / dt);
  for (long k = 0; k <= steps; ++k) {
    const double z[5] = {p.x, p.y, p.theta, p.v, p.omega};
    const int status = biotrack_controller_step(c, k * dt, z, tau);
    if (status != BIOTRACK_OK) {
      fprintf(stderr, "t = %g s: %s\n", k * dt, biotrack_status_text(status));
      biotrack_controller_destroy(c);
      return 1;
    }
    plant_advance(&p, tau, dt);
  }
  /* The tracking error of the last step: |(e1, e2)| is the distance to the reference point. */
  biotrack_controller_signals(c, signals);
  const double position_error = hypot(signals[13], signals[14]);
  biotrack_controller_destroy(c);
  printf("after %g s: x = %.4f m, y = %.4f m, theta = %.4f rad, position error %.2e m\n", seconds,
         p.x, p.y, p.theta, position_error);
  return position_error < 0.1 ? 0 : 2;
}
