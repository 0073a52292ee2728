#include "biotrack/estimation/estimator.h"

#include "biotrack/config/config.h"

namespace biotrack {

namespace {
class PassThrough final : public StateEstimator {
 public:
  StateVector Update(double, const StateVector& z, const WheelTorques<double>&,
                     EstimatorStatus*) override {
    return z;
  }
};
}  // namespace

std::unique_ptr<StateEstimator> MakeStateEstimator(const SimConfig&, const StateVector&) {
  return std::make_unique<PassThrough>();
}

}  // namespace biotrack
