#pragma once
// The measurement faults of a config's `faults:` list (docs/theory.md 5.9) as the sampled loop
// applies them to what its sensors report, after the measurement noise and before the controller
// sees it. A fault is active for samples at <= t < until and acts on one sensor (pose: x, y,
// theta; velocity: v, omega). Active faults apply in list order:
//   measurement_bias  z += bias
//   stuck             z = the reading the sensor delivered at the last sample before the fault
//                     (at t = 0, the first reading)
//   outliers          each component, with probability `rate` per sample, z_i += +-size_i
//                     (random sign); its own random stream per fault, so the measurement noise
//                     and every other draw of the run are those of the run without it
//   dropout           no reading: the controller's filters predict only (runtime Measurement)
// Model faults (state_scale, increment_scale) are not applied here: they reach the filters'
// process models (estimation/process_model.h).

#include <array>
#include <cstdint>
#include <vector>

#include "biotrack/config/config.h"
#include "biotrack/core/random.h"
#include "biotrack/runtime/controller.h"

namespace biotrack {

class SensorFaults {
 public:
  SensorFaults(const std::vector<FaultConfig>& faults, std::uint64_t seed, double dt);
  bool empty() const { return faults_.empty(); }
  /// Applies the faults active at t to z (the noisy reading of both sensors).
  void Apply(double t, runtime::Measurement* z);

 private:
  struct Active {
    FaultConfig config;
    SplitMix64 rng{0};
    bool captured = false;
    std::array<double, 3> held{0, 0, 0};  ///< stuck: the frozen reading
  };
  std::vector<Active> faults_;
  double slack_;
  std::array<double, 3> last_pose_{0, 0, 0}, last_velocity_{0, 0, 0};
  bool have_pose_ = false, have_velocity_ = false;
};

}  // namespace biotrack
