#pragma once
// The bridge from the controller's 4-state joint model (model/joint_model.hpp) to the joint filter: the
// model's thetaddot row split into the part that depends on the filter's state (theta, thetadot -> filter
// params) and the part driven by the pressures (computed every step from the measured P_0, P_1 and the
// commanded P_D0, P_D1).
//
//   thetaddot = A(0,1) theta + A(0,0) thetadot + A(0,2) P_0 + A(0,3) P_1 + B(0,0) P_D0 + B(0,1) P_D1

#include "softjoint/estimation/joint_filter.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::estimation {

template <typename Scalar>
struct ModelAccelRow {
  Scalar from_theta_per_s2 = Scalar(0);
  Scalar from_thetadot_per_s = Scalar(0);
  Scalar from_p0_rad_per_s2_per_kPa = Scalar(0);
  Scalar from_p1_rad_per_s2_per_kPa = Scalar(0);
  Scalar from_pd0_rad_per_s2_per_kPa = Scalar(0);
  Scalar from_pd1_rad_per_s2_per_kPa = Scalar(0);
  // How an equilibrium-angle offset d (the filter's disturbance state) enters: where theta does, with the
  // opposite sign (theta_e - theta = plane(P) + d - theta). Zero for a model without a restoring term (Eq. 7).
  Scalar from_disturbance_per_s2 = Scalar(0);

  // The filter's drive input: the pressure-dependent part of thetaddot.
  Scalar drive_rad_per_s2(Scalar p0_kPa, Scalar p1_kPa, Scalar pd0_kPa, Scalar pd1_kPa) const {
    return from_p0_rad_per_s2_per_kPa * p0_kPa + from_p1_rad_per_s2_per_kPa * p1_kPa +
           from_pd0_rad_per_s2_per_kPa * pd0_kPa + from_pd1_rad_per_s2_per_kPa * pd1_kPa;
  }
};

// Reads the thetaddot row (model::kThetaDot) of a continuous model.
template <typename Scalar>
ModelAccelRow<Scalar> accel_row_from_model(const model::ContinuousModel& model);

// Copies the state-dependent coefficients (theta, thetadot, disturbance) into the filter's parameters (validate them again afterwards:
// a stiff model may need a shorter gates.max_step_s).
template <typename Scalar>
void apply_accel_row(const ModelAccelRow<Scalar>& row, JointFilterParams<Scalar>* params);

}  // namespace softjoint::estimation
