#include "rdv/planner/energy_estimate.hpp"

#include <cmath>

#include "rdv/common/error.hpp"

namespace rdv::planner {

EnergyEstimator::EnergyEstimator(EnergyPrior prior) : prior_(prior) {
  if (!(std::isfinite(prior_.mean) && prior_.mean > 0.0))
    throw InputError("energy prior: the mean multiplier must be finite and > 0");
  if (!(std::isfinite(prior_.sd) && prior_.sd > 0.0)) throw InputError("energy prior: the sd must be finite and > 0");
  if (!(std::isfinite(prior_.measurement_sd) && prior_.measurement_sd >= 0.0))
    throw InputError("energy prior: the measurement sd must be finite and >= 0");
  reset();
}

void EnergyEstimator::reset() {
  precision_ = 1.0 / (prior_.sd * prior_.sd);
  weighted_ = prior_.mean * precision_;
  legs_ = 0;
  last_ratio_ = 0.0;
}

double EnergyEstimator::sd() const { return 1.0 / std::sqrt(precision_); }

bool EnergyEstimator::observe(double measured_j, double predicted_j, double model_cv) {
  if (!(std::isfinite(measured_j) && std::isfinite(predicted_j) && predicted_j > 0.0 && std::isfinite(model_cv) &&
        model_cv >= 0.0))
    return false;
  const double var = model_cv * model_cv + prior_.measurement_sd * prior_.measurement_sd;
  if (!(var > 0.0)) return false;  // a noiseless leg would pin F exactly: not a model we have
  const double y = measured_j / predicted_j;
  precision_ += 1.0 / var;
  weighted_ += y / var;
  ++legs_;
  last_ratio_ = y;
  return true;
}

}  // namespace rdv::planner
