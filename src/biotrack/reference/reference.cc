#include "biotrack/reference/reference.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace biotrack {

DesiredMotion ComputeDesiredMotion(const ReferenceSample& s) {
  DesiredMotion m;
  m.x = s.x;
  m.y = s.y;
  const double v2 = s.dx * s.dx + s.dy * s.dy;
  const double v = std::sqrt(v2);
  if (v < kMinReferenceSpeed) {
    if (std::isfinite(s.heading)) m.theta = s.heading;
    return m;
  }
  m.v = v;
  m.theta = std::atan2(s.dy, s.dx);
  m.omega = (s.dx * s.ddy - s.dy * s.ddx) / v2;
  m.v_dot = (s.dx * s.ddx + s.dy * s.ddy) / v;
  m.omega_dot = (s.dx * s.dddy - s.dy * s.dddx) / v2 - 2.0 * m.omega * m.v_dot / v;
  return m;
}

std::vector<double> Reference::Breakpoints(double) const { return {}; }

LineReference::LineReference(double x0, double y0, double vx, double vy)
    : x0_(x0), y0_(y0), vx_(vx), vy_(vy) {}

ReferenceSample LineReference::Evaluate(double t) const {
  ReferenceSample s;
  s.x = x0_ + vx_ * t;
  s.y = y0_ + vy_ * t;
  s.dx = vx_;
  s.dy = vy_;
  return s;
}

CircleReference::CircleReference(double cx, double cy, double radius, double rate, double phase)
    : cx_(cx), cy_(cy), r_(radius), w_(rate), phi_(phase) {}

ReferenceSample CircleReference::Evaluate(double t) const {
  const double a = w_ * t + phi_;
  const double c = std::cos(a), sn = std::sin(a);
  const double w2 = w_ * w_;
  ReferenceSample s;
  s.x = cx_ + r_ * c;
  s.y = cy_ + r_ * sn;
  s.dx = -r_ * w_ * sn;
  s.dy = r_ * w_ * c;
  s.ddx = -r_ * w2 * c;
  s.ddy = -r_ * w2 * sn;
  s.dddx = r_ * w2 * w_ * sn;
  s.dddy = -r_ * w2 * w_ * c;
  return s;
}

StepPathReference::StepPathReference(Variant v) : variant_(v) {}

ReferenceSample StepPathReference::Evaluate(double t) const {
  ReferenceSample s;
  s.dx = 1.0;
  if (t < kSwitchTime) {
    s.x = 2.0 + t;
    s.y = 2.0;
    return s;
  }
  s.y = 3.0;
  switch (variant_) {
    case Variant::kA:
      s.x = 11.0 + t;
      break;
    case Variant::kB:
      s.x = 11.0 + (t - kSwitchTime);
      break;
    case Variant::kC:
      s.x = 2.0 + t;
      break;
  }
  return s;
}

std::vector<double> StepPathReference::Breakpoints(double t_end) const {
  if (t_end > kSwitchTime) return {kSwitchTime};
  return {};
}

FigureEightReference::FigureEightReference(double cx, double cy, double ax, double ay, double rate,
                                           double phase)
    : cx_(cx), cy_(cy), ax_(ax), ay_(ay), w_(rate), phi_(phase) {}

ReferenceSample FigureEightReference::Evaluate(double t) const {
  const double a = w_ * t + phi_;
  const double w = w_, w2 = w * w, w3 = w2 * w;
  const double s1 = std::sin(a), c1 = std::cos(a);
  const double s2 = std::sin(2 * a), c2 = std::cos(2 * a);
  ReferenceSample s;
  s.x = cx_ + ax_ * s1;
  s.dx = ax_ * w * c1;
  s.ddx = -ax_ * w2 * s1;
  s.dddx = -ax_ * w3 * c1;
  s.y = cy_ + ay_ * s2;
  s.dy = 2 * ay_ * w * c2;
  s.ddy = -4 * ay_ * w2 * s2;
  s.dddy = -8 * ay_ * w3 * c2;
  return s;
}

SplineReference::SplineReference(std::vector<double> times, std::vector<double> xs,
                                 std::vector<double> ys)
    : t_(std::move(times)) {
  if (t_.size() < 2 || xs.size() != t_.size() || ys.size() != t_.size())
    throw std::invalid_argument("spline reference: need at least two points of (t, x, y)");
  for (size_t i = 1; i < t_.size(); ++i)
    if (!(t_[i] > t_[i - 1]))
      throw std::invalid_argument("spline reference: times must increase strictly");
  x_ = Fit(t_, xs);
  y_ = Fit(t_, ys);
}

std::unique_ptr<SplineReference> SplineReference::ThroughWaypoints(
    const std::vector<std::array<double, 2>>& points, double speed, bool stop) {
  std::vector<double> t{0.0}, xs, ys;
  for (size_t i = 0; i < points.size(); ++i) {
    xs.push_back(points[i][0]);
    ys.push_back(points[i][1]);
    if (i > 0) {
      const double chord =
          std::hypot(points[i][0] - points[i - 1][0], points[i][1] - points[i - 1][1]);
      t.push_back(t.back() + chord / speed);
    }
  }
  auto r = std::make_unique<SplineReference>(std::move(t), std::move(xs), std::move(ys));
  if (stop) r->StopAtEnd();
  return r;
}

void SplineReference::StopAtEnd() {
  const size_t n = t_.size();
  const double d = std::min(1.0, t_[n - 1] - t_[n - 2]);
  stop_ = true;
  warp_start_ = t_[n - 1] - d;
  warp_length_ = 2.0 * d;
}

// Natural cubic spline: second derivatives M_i from the tridiagonal system
// h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (slope_i - slope_{i-1}), M_0 = M_n = 0,
// solved by the Thomas algorithm.
SplineReference::Axis SplineReference::Fit(const std::vector<double>& t,
                                           const std::vector<double>& v) {
  const size_t n = t.size();
  Axis a;
  a.value = v;
  a.second.assign(n, 0.0);
  if (n < 3) return a;
  std::vector<double> diag(n, 1.0), upper(n, 0.0), rhs(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const double lower = h0;
    diag[i] = 2.0 * (h0 + h1);
    upper[i] = h1;
    rhs[i] = 6.0 * ((v[i + 1] - v[i]) / h1 - (v[i] - v[i - 1]) / h0);
    // Eliminate the lower diagonal against row i-1.
    const double m = lower / diag[i - 1];
    diag[i] -= m * upper[i - 1];
    rhs[i] -= m * rhs[i - 1];
  }
  for (size_t i = n - 1; i-- > 1;) a.second[i] = (rhs[i] - upper[i] * a.second[i + 1]) / diag[i];
  return a;
}

void SplineReference::EvalAxis(const Axis& a, double t, double* p, double* d1, double* d2,
                               double* d3) const {
  const size_t n = t_.size();
  auto segment_slope = [&](size_t i, double at_left) {
    // derivative of segment i (between knots i and i+1) at its left (1) or right (0) end
    const double h = t_[i + 1] - t_[i];
    const double s = (a.value[i + 1] - a.value[i]) / h;
    return at_left > 0.5 ? s - h * (2.0 * a.second[i] + a.second[i + 1]) / 6.0
                         : s + h * (a.second[i] + 2.0 * a.second[i + 1]) / 6.0;
  };
  if (t <= t_[0]) {
    const double slope = segment_slope(0, 1.0);
    *p = a.value[0] + slope * (t - t_[0]);
    *d1 = slope;
    *d2 = *d3 = 0.0;
    return;
  }
  if (t >= t_[n - 1]) {
    const double slope = segment_slope(n - 2, 0.0);
    *p = a.value[n - 1] + slope * (t - t_[n - 1]);
    *d1 = slope;
    *d2 = *d3 = 0.0;
    return;
  }
  const size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double h = t_[i + 1] - t_[i];
  const double u = t - t_[i], w = t_[i + 1] - t;
  const double m0 = a.second[i], m1 = a.second[i + 1];
  const double y0 = a.value[i], y1 = a.value[i + 1];
  *p = m0 * w * w * w / (6 * h) + m1 * u * u * u / (6 * h) + (y0 / h - m0 * h / 6) * w +
       (y1 / h - m1 * h / 6) * u;
  *d1 =
      -m0 * w * w / (2 * h) + m1 * u * u / (2 * h) - (y0 / h - m0 * h / 6) + (y1 / h - m1 * h / 6);
  *d2 = m0 * w / h + m1 * u / h;
  *d3 = (m1 - m0) / h;
}

ReferenceSample SplineReference::EvaluateSpline(double t) const {
  ReferenceSample s;
  EvalAxis(x_, t, &s.x, &s.dx, &s.ddx, &s.dddx);
  EvalAxis(y_, t, &s.y, &s.dy, &s.ddy, &s.dddy);
  return s;
}

ReferenceSample SplineReference::Evaluate(double t) const {
  if (!stop_ || t <= warp_start_) return EvaluateSpline(t);
  // sigma(t) = t1 + L (u - H(u)), H(u) = 2.5u^4 - 3u^5 + u^6 = integral of h; H(1) = 1/2.
  const double len = warp_length_;
  const double u = std::min((t - warp_start_) / len, 1.0);
  const double u2 = u * u, u3 = u2 * u;
  const double h = u3 * (10.0 - 15.0 * u + 6.0 * u2);
  const double big_h = u2 * u2 * (2.5 - 3.0 * u + u2);
  const double h1 = 30.0 * u2 * (1.0 - u) * (1.0 - u);
  const double h2 = 60.0 * u - 180.0 * u2 + 120.0 * u3;
  const double sigma = u >= 1.0 ? t_.back() : warp_start_ + len * (u - big_h);
  const double s1 = u >= 1.0 ? 0.0 : 1.0 - h;
  const double s2 = u >= 1.0 ? 0.0 : -h1 / len;
  const double s3 = u >= 1.0 ? 0.0 : -h2 / (len * len);
  const ReferenceSample g = EvaluateSpline(sigma);
  ReferenceSample r;
  r.x = g.x;
  r.y = g.y;
  r.dx = g.dx * s1;
  r.dy = g.dy * s1;
  r.ddx = g.ddx * s1 * s1 + g.dx * s2;
  r.ddy = g.ddy * s1 * s1 + g.dy * s2;
  r.dddx = g.dddx * s1 * s1 * s1 + 3.0 * g.ddx * s1 * s2 + g.dx * s3;
  r.dddy = g.dddy * s1 * s1 * s1 + 3.0 * g.ddy * s1 * s2 + g.dy * s3;
  r.heading = std::atan2(g.dy, g.dx);
  return r;
}

std::vector<double> SplineReference::Breakpoints(double t_end) const {
  std::vector<double> out;
  for (double tk : t_)
    if (tk > 0.0 && tk < t_end && (!stop_ || tk < warp_start_)) out.push_back(tk);
  if (stop_)
    for (double tk : {warp_start_, warp_start_ + warp_length_})
      if (tk > 0.0 && tk < t_end && (out.empty() || tk > out.back())) out.push_back(tk);
  return out;
}

}  // namespace biotrack
