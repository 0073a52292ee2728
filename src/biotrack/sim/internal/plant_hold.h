#pragma once
// The plant over one sample with the wheel torques held (sampled mode, docs/theory.md 6 step 7),
// without an ODE solver. With d = 0 the velocity dynamics do not depend on the pose, so over u in
// [0, h] from (x0, y0, theta0, v0, omega0):
//   v(u)     = v0 + a_v u + I1_v(u),        a = Mbar^-1 Bbar tau (held)
//   omega(u) = omega0 + a_w u + I1_w(u),    I1, I2: first and second integrals of the
//   theta(u) = theta0 + omega0 u + a_w u^2/2 + I2_w(u)   disturbance (closed forms)
//   x(h) = x0 + int_0^h v cos(theta) du,    y(h) = y0 + int_0^h v sin(theta) du
// The two quadratures use 6-point Gauss-Legendre on sub-intervals over which theta turns by at
// most 0.5 rad and the disturbance's fastest sinusoid by at most 0.5 rad: the rule's error
// there is below 1e-16 relative (its error constant for n = 6 is 2e-16 times the 12th
// derivative, which scales as 0.5^12), i.e. round-off. Breakpoints of the disturbance (a step)
// split the span.
//
// With viscous friction (b_v, b_w) > 0 the velocities are first-order lags, still in closed
// form (lambda = -b of the channel, phi1(z) = (e^z - 1)/z, phi2(z) = (e^z - 1 - z)/z^2):
//   v(u)     = v0 e^(lambda u) + a_v u phi1(lambda u) + F_v(u)
//   theta(u) = theta0 + omega0 u phi1(lambda u) + a_w u^2 phi2(lambda u) + G_w(u)
// F = int_0^u e^(lambda (u - r)) delta(t0 + r) dr and G its integral
// (Disturbance::IntegrateDamped); b = 0 gives the forms above. `simulation.plant_integrator:
// cvodes` integrates the same plant with CVODES instead; the tests check that both agree.

#include <array>

#include "biotrack/model/disturbance.h"
#include "biotrack/model/robot.h"

namespace biotrack {

struct PlantState {
  double x = 0, y = 0, theta = 0, v = 0, omega = 0;
};

/// Advances `state` from t0 to t0 + h with the accelerations `held` (from the held torque) and
/// the disturbance acting. Returns the number of quadrature sub-intervals used.
int AdvancePlantHeld(const Disturbance& disturbance, const BodyAccel<double>& held, double t0,
                     double h, PlantState* state);
/// The same with viscous friction (b_v, b_w) >= 0 [1/s] acting on (v, omega).
int AdvancePlantHeld(const Disturbance& disturbance, const BodyAccel<double>& held,
                     const std::array<double, 2>& friction, double t0, double h, PlantState* state);

}  // namespace biotrack
