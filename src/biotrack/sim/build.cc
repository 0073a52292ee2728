#include "biotrack/sim/build.h"

#include <cstdio>
#include <filesystem>

#include "biotrack/core/error.h"
#include "biotrack/core/random.h"
#include "biotrack/io/csv.h"

namespace biotrack {

std::unique_ptr<Reference> BuildReference(const ReferenceConfig& r, const std::string& base_dir) {
  using T = ReferenceConfig::Type;
  switch (r.type) {
    case T::kLine:
      return std::make_unique<LineReference>(r.start[0], r.start[1], r.velocity[0], r.velocity[1]);
    case T::kCircle:
      return std::make_unique<CircleReference>(r.center[0], r.center[1], r.radius, r.angular_rate,
                                               r.phase);
    case T::kStepPath: {
      using V = StepPathReference::Variant;
      const V v = r.variant == ReferenceConfig::StepVariant::kA   ? V::kA
                  : r.variant == ReferenceConfig::StepVariant::kB ? V::kB
                                                                  : V::kC;
      return std::make_unique<StepPathReference>(v);
    }
    case T::kFigureEight:
      return std::make_unique<FigureEightReference>(r.center[0], r.center[1], r.size[0], r.size[1],
                                                    r.angular_rate, r.phase);
    case T::kWaypoints:
      return SplineReference::ThroughWaypoints(r.points, r.speed,
                                               r.end == ReferenceConfig::End::kStop);
    case T::kCsv: {
      std::filesystem::path p(r.file);
      if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
      const std::string file = p.string();
      const CsvTable t = ReadCsv(file, {"t", "x", "y"});
      const auto& ts = t.Column("t", file);
      if (ts.size() < 2) throw InputError(file + ": expected at least two rows of t,x,y");
      for (size_t i = 1; i < ts.size(); ++i)
        if (!(ts[i] > ts[i - 1]))
          throw InputError(file + ":" + std::to_string(t.lines[i]) +
                           ": column 't' must increase strictly");
      return std::make_unique<SplineReference>(ts, t.Column("x", file), t.Column("y", file));
    }
  }
  throw InputError("reference.type: unknown");
}

std::string PathEndWarning(const SimConfig& c) {
  const ReferenceConfig& r = c.reference;
  if (r.type != ReferenceConfig::Type::kWaypoints || r.points.size() < 2) return "";
  const bool stop = r.end == ReferenceConfig::End::kStop;
  const double end = SplineReference::ThroughWaypoints(r.points, r.speed, stop)->EndTime();
  if (c.simulation.duration <= end) return "";
  char buf[320];
  std::snprintf(buf, sizeof buf,
                stop ? "the run (%.6g s) outlasts the waypoint path: the reference comes to rest "
                       "on the last point at t = %.6g s and holds it from then on"
                     : "the run (%.6g s) outlasts the waypoint path: the reference passes the "
                       "last point at t = %.6g s and continues in a straight line (end: "
                       "continue; end: stop stops there)",
                c.simulation.duration, end);
  return buf;
}

Disturbance BuildDisturbance(const SimConfig& c) {
  return Disturbance(c.disturbance, c.robot, DeriveSeed(c.seed, 0xd157));
}

}  // namespace biotrack
