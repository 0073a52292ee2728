// Drives a simulated differential-drive robot with an exported biotrack controller through the
// C++ API (biotrack::runtime::Controller), the desired motion coming from the program's own
// planner (StepDesired): a straight line y = 1 m at 0.5 m/s, as a Nav2 planner would hand it.
//   drive_cc DEPLOYMENT_FILE [SECONDS]
// The plant is the controller's own model (friction and bias included), integrated with 20
// Euler sub-steps per period.
// Exits 0 when the final position error is below 0.1 m, 1 on an error, 2 otherwise.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "biotrack/deploy/load.h"
#include "biotrack/runtime/controller.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DEPLOYMENT_FILE [SECONDS]\n", argv[0]);
    return 1;
  }
  try {
    namespace rt = biotrack::runtime;
    const rt::ControllerParams params = biotrack::LoadControllerParams(argv[1]);
    rt::Controller controller(params);  // everything allocated here; Step allocates nothing
    const double seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
    const double dt = controller.period();
    const biotrack::RobotParams& robot = params.robot;
    double x = 0, y = 0, theta = 0, v = 0, omega = 0;
    const long steps = static_cast<long>(seconds / dt);
    for (long k = 0; k <= steps; ++k) {
      const double t = k * dt;
      biotrack::DesiredMotion d;  // the planner: x_d = 0.5 t, y_d = 1, heading 0
      d.x = 0.5 * t;
      d.y = 1.0;
      d.v = 0.5;
      biotrack::WheelTorques<double> tau;
      const rt::Status s = controller.StepDesired(t, {{x, y, theta}, {v, omega}}, d, &tau);
      if (s != rt::Status::kOk) {
        std::fprintf(stderr, "t = %g s: %s\n", t, rt::StatusText(s));
        return 1;
      }
      const double h = dt / 20;
      for (int i = 0; i < 20; ++i) {
        v += h * ((tau.left + tau.right) / (robot.mass * robot.wheel_radius) -
                  robot.viscous_friction[0] * v + robot.accel_bias[0]);
        omega +=
            h * (robot.half_track * (tau.right - tau.left) / (robot.inertia * robot.wheel_radius) -
                 robot.viscous_friction[1] * omega + robot.accel_bias[1]);
        x += h * v * std::cos(theta);
        y += h * v * std::sin(theta);
        theta += h * omega;
      }
    }
    const double error = std::hypot(controller.signals().e.e1, controller.signals().e.e2);
    std::printf("after %g s: x = %.4f m, y = %.4f m, theta = %.4f rad, position error %.2e m\n",
                seconds, x, y, theta, error);
    return error < 0.1 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
