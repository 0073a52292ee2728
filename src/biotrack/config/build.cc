#include "biotrack/config/build.h"
#include "biotrack/core/internal/hash.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "biotrack/config/estimation.h"
#include "biotrack/core/error.h"
#include "biotrack/core/random.h"
#include "biotrack/io/atomic_file.h"
#include "biotrack/io/csv.h"

namespace biotrack {

namespace {
std::string ResolvedPath(const std::string& file, const std::string& base_dir) {
  std::filesystem::path p(file);
  if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
  return p.string();
}
}  // namespace

std::vector<std::string> InputFiles(const SimConfig& c) {
  std::vector<std::string> files;
  if (c.reference.type == ReferenceConfig::Type::kCsv && !c.reference.file.empty())
    files.push_back(ResolvedPath(c.reference.file, c.base_dir));
  return files;
}

std::string InputFilesDigest(const SimConfig& c) {
  std::string out;
  for (const std::string& f : InputFiles(c)) {
    // The content only: the config text names the file, and the same campaign run from two
    // checkouts (shards on other machines) reads it from different absolute paths.
    out += "input_file_fnv1a " + Hex16(Fnv1a(ReadFile(f))) + "\n";
  }
  return out;
}

std::unique_ptr<Reference> BuildReference(const ReferenceConfig& r, const std::string& base_dir,
                                          double horizon) {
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
      const std::string file = ResolvedPath(r.file, base_dir);
      const CsvTable t = ReadCsv(file, {"t", "x", "y"});
      const auto& ts = t.Column("t", file);
      if (ts.size() < 2) throw InputError(file + ": expected at least two rows of t,x,y");
      for (size_t i = 1; i < ts.size(); ++i)
        if (!(ts[i] > ts[i - 1]))
          throw InputError(file + ":" + std::to_string(t.lines[i]) +
                           ": column 't' must increase strictly");
      // Rows must span the run (to a part in 1e9 of its length: times written with 9 digits).
      const double slack = 1e-9 * std::max(1.0, horizon);
      if (horizon > 0 && (ts.front() > slack || ts.back() < horizon - slack)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "covers t = %.9g .. %.9g s, but the run lasts 0 .. %.9g s",
                      ts.front(), ts.back(), horizon);
        throw InputError(file + ": column 't' " + buf +
                         " (simulation.duration); a CSV reference is not extrapolated: give "
                         "rows for the whole run, or shorten simulation.duration");
      }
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
  // A wheel-torque disturbance acts on the real robot: converted through the plant's Mbar^-1 Bbar.
  return Disturbance(c.disturbance, ResolvedPlant(c).body, DeriveSeed(c.seed, 0xd157));
}

runtime::ControllerParams ControllerParamsFromConfig(const SimConfig& c,
                                                     std::shared_ptr<const Reference> reference) {
  runtime::ControllerParams p;
  p.robot = c.robot;
  p.structure = StructureFromConfig(c.controller);
  p.gains = GainsFromConfig(c.controller);
  p.measurement_range = c.controller.measurement_range;
  p.sample_time = c.simulation.sample_time;
  p.backward_difference = c.simulation.reference_derivative ==
                          SimulationConfig::ReferenceDerivative::kBackwardDifference;
  if (c.estimation.enabled) {
    const InitialStateConfig& s = c.initial_state;
    const FilterConfig& vf = c.estimation.velocity_filter;
    const FilterConfig& pf = c.estimation.pose_filter;
    p.velocity_filter = {FilterKindOf(vf),
                         VelocityFilterParams(vf, c.noise.velocity, Eigen::Vector2d(s.v, s.omega))};
    p.pose_filter = {FilterKindOf(pf),
                     PoseFilterParams(pf, c.noise.pose, Eigen::Vector3d(s.x, s.y, s.theta))};
  }
  p.reference = std::move(reference);
  return p;
}

runtime::FilterFaults FilterFaultsFromConfig(const SimConfig& c) {
  return {VelocityFaults(c.faults), PoseFaults(c.faults)};
}

}  // namespace biotrack
