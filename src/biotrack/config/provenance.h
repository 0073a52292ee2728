#pragma once
// The keys of a tuned config's provenance block that a later step reads back. `biotrack tune`
// writes them into tuned.yaml's `provenance:` (tuning/report.cc), `biotrack export` carries that
// block into the deployment file and adds its own `biotrack_export` entry (deploy/export.cc), and
// `biotrack export --check` reads them from the file (ReadRecordedProvenance, deploy/export.h).
// Writers and the reader name them through these constants, so the layout is decided here once.
//
//   provenance:
//     verification: {tracking_tolerance: m, duration: s, ...}   the final phase's run
//     disturbance_bound: [dv, dw]                                the bound the margins were tuned
//     at constraints: {disturbance_margin4: {limit: dv, ...}, disturbance_margin5: {limit: dw,
//     ...}}
//                                                                (the bound, in files written
//                                                                before disturbance_bound)
//     biotrack_export:
//       filter_cov_scales: {velocity_filter: {process_cov_scale: q, meas_cov_scale: r}, ...}

namespace biotrack::provenance {

inline constexpr char kVerification[] = "verification";
inline constexpr char kTrackingTolerance[] = "tracking_tolerance";
inline constexpr char kDuration[] = "duration";
inline constexpr char kDisturbanceBound[] = "disturbance_bound";
inline constexpr char kConstraints[] = "constraints";
inline constexpr char kConstraintLimit[] = "limit";
/// The two margin constraints whose limits are the bound (velocity, angular).
inline constexpr const char* kBoundConstraints[2] = {"disturbance_margin4", "disturbance_margin5"};
inline constexpr char kExport[] = "biotrack_export";
inline constexpr char kFilterCovScales[] = "filter_cov_scales";
inline constexpr char kProcessCovScale[] = "process_cov_scale";
inline constexpr char kMeasCovScale[] = "meas_cov_scale";

}  // namespace biotrack::provenance
