#include "softjoint/estimation/model_coupling.hpp"

namespace softjoint::estimation {

template <typename Scalar>
ModelAccelRow<Scalar> accel_row_from_model(const model::ContinuousModel& m) {
  ModelAccelRow<Scalar> row;
  row.from_theta_per_s2 = static_cast<Scalar>(m.A(model::kThetaDot, model::kTheta));
  row.from_thetadot_per_s = static_cast<Scalar>(m.A(model::kThetaDot, model::kThetaDot));
  row.from_p0_rad_per_s2_per_kPa = static_cast<Scalar>(m.A(model::kThetaDot, model::kP0));
  row.from_p1_rad_per_s2_per_kPa = static_cast<Scalar>(m.A(model::kThetaDot, model::kP1));
  row.from_pd0_rad_per_s2_per_kPa = static_cast<Scalar>(m.B(model::kThetaDot, 0));
  row.from_pd1_rad_per_s2_per_kPa = static_cast<Scalar>(m.B(model::kThetaDot, 1));
  row.from_disturbance_per_s2 = static_cast<Scalar>(-m.A(model::kThetaDot, model::kTheta));
  return row;
}

template <typename Scalar>
void apply_accel_row(const ModelAccelRow<Scalar>& row, JointFilterParams<Scalar>* params) {
  params->accel_from_theta_per_s2 = row.from_theta_per_s2;
  params->accel_from_thetadot_per_s = row.from_thetadot_per_s;
  params->accel_from_disturbance_per_s2 = row.from_disturbance_per_s2;
}

template ModelAccelRow<float> accel_row_from_model(const model::ContinuousModel&);
template ModelAccelRow<double> accel_row_from_model(const model::ContinuousModel&);
template void apply_accel_row(const ModelAccelRow<float>&, JointFilterParams<float>*);
template void apply_accel_row(const ModelAccelRow<double>&, JointFilterParams<double>*);

}  // namespace softjoint::estimation
