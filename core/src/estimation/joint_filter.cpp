#include "softjoint/estimation/joint_filter.hpp"

#include <cmath>

#include "scalar_update.hpp"
#include "softjoint/estimation/sin_cos.hpp"

namespace softjoint::estimation {
namespace {

template <typename Scalar>
using Mat7 = Eigen::Matrix<Scalar, kJointStates, kJointStates>;
template <typename Scalar>
using G7 = detail::Gaussian<Scalar, kJointStates>;
// The measurement rows: the gyro's has 2 nonzeros, the accelerometer's tangential 5, its radial 3.
template <typename Scalar>
using Row = detail::SparseRow<Scalar, 5>;

// With a_d = 0 the disturbance does not enter the model: it is neither propagated nor estimated.
template <typename Scalar>
bool has_disturbance(const JointFilterParams<Scalar>& p) {
  return p.accel_from_disturbance_per_s2 != Scalar(0);
}

template <typename Scalar>
[[gnu::noinline]] Mat7<Scalar> initial_covariance(const JointFilterParams<Scalar>& p) {
  Mat7<Scalar> P = Mat7<Scalar>::Zero();
  P(kJointTheta, kJointTheta) = p.initial_theta_sigma_rad * p.initial_theta_sigma_rad;
  P(kJointThetaDot, kJointThetaDot) = p.initial_thetadot_sigma_rad_per_s * p.initial_thetadot_sigma_rad_per_s;
  P(kJointBias, kJointBias) = p.initial_bias_sigma_rad_per_s * p.initial_bias_sigma_rad_per_s;
  // Without a disturbance model d is a known zero (a tiny variance keeps P definite for the health check).
  const Scalar sd = has_disturbance(p) ? p.initial_disturbance_sigma_rad : Scalar(1e-6);
  P(kJointDisturbance, kJointDisturbance) = sd * sd;
  // a_u starts at its stationary spread, q_u^2 tau_u / 2.
  P(kJointUnmodelledAccel, kJointUnmodelledAccel) = p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s *
                                                    p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s *
                                                    p.unmodelled_accel_time_constant_s * Scalar(0.5);
  const Scalar sb = p.initial_accel_bias_sigma_m_per_s2;
  P(kJointAccelBiasX, kJointAccelBiasX) = sb * sb;
  P(kJointAccelBiasY, kJointAccelBiasY) = sb * sb;
  return P;
}

// The model's thetaddot at the state x (without the process noise), disturbance included.
template <typename Scalar>
Scalar model_accel(const JointFilterParams<Scalar>& p, const G7<Scalar>& g, Scalar drive) {
  return p.accel_from_theta_per_s2 * g.x[kJointTheta] + p.accel_from_thetadot_per_s * g.x[kJointThetaDot] +
         p.accel_from_disturbance_per_s2 * g.x[kJointDisturbance] + g.x[kJointUnmodelledAccel] + drive;
}

// x' = A x + [0; 1] drive on [theta, thetadot], A = [[0, 1], [a0, a1]], discretized by exp(A dt) to second
// order: F2 = I + A dt + A^2 dt^2/2 with A^2 = [[a0, a1], [a0 a1, a0 + a1^2]], G = (I dt + A dt^2/2) [0; 1].
// The neglected third-order term is (rho dt)^3 / 6 with rho dt <= 0.5 (validate), far below the noise at
// 1 kHz. Q is the white-acceleration model's exact covariance for A = [[0, 1], [0, 0]]; the coupling through
// a0, a1 changes it only at order dt^2 relative. The disturbances d and a_u, constant over the step, enter like
// the drive: their columns of F are a_d G and G; a_u decays by 1 - dt / tau_u. Their random walks add q dt to
// their own variances; the leakage of a walk into theta and thetadot within one step is of order dt^2 smaller.
// P = F P F' + Q for this filter's F, which is the identity but for the theta and thetadot rows (their columns
// theta, thetadot, d, a_u) and a_u's decay c. By blocks, with D = {theta, thetadot} and s_j = c for a_u, else 1:
//   B = F_D P (2 x 7),  P'_DD = B_D. F_D' + Q_DD,  P'_Dj = s_j B_j (j not in D),  P'_ij = s_i s_j P_ij (i, j not in D)
// so only B's 14 four-term dots, three more for the DD block and a_u's row are computed (about a fifth of the
// dense 7 x 7 product's multiplications, which keeps the 1 kHz tick within its budget on the Cortex-M4F),
// each entry once and mirrored, so P' is exactly symmetric. F is passed as those two rows and the decay, Q as
// its nonzero entries (the theta/thetadot block and the diagonal).
constexpr int kDense[4] = {kJointTheta, kJointThetaDot, kJointDisturbance, kJointUnmodelledAccel};
template <typename Scalar>
struct JointTransition {
  Scalar rows[2][4];  // F's theta and thetadot rows at the columns kDense
  Scalar decay;       // F(a_u, a_u)
};
template <typename Scalar>
struct JointProcessNoise {
  Scalar theta_thetadot;          // Q(theta, thetadot) = Q(thetadot, theta)
  Scalar diagonal[kJointStates];  // Q(i, i)
};

template <typename Scalar>
void propagate_joint(Scalar (&P)[kJointStates][kJointStates], const JointTransition<Scalar>& F,
                     const JointProcessNoise<Scalar>& Q) {
  static_assert(kJointTheta == 0 && kJointThetaDot == 1, "D is rows and columns 0, 1");
  Scalar B[2][kJointStates];
  for (int r = 0; r < 2; ++r) {
    for (int j = 0; j < kJointStates; ++j) {
      Scalar acc = Scalar(0);
      for (int k = 0; k < 4; ++k) acc += F.rows[r][k] * P[kDense[k]][j];
      B[r][j] = acc;
    }
  }
  const Scalar c = F.decay;
  // B holds all that D's rows and columns need from P: the rest is updated in place.
  for (int j = 2; j < kJointStates; ++j) {
    const Scalar v = c * P[kJointUnmodelledAccel][j];
    P[kJointUnmodelledAccel][j] = v;
    P[j][kJointUnmodelledAccel] = v;
  }
  P[kJointUnmodelledAccel][kJointUnmodelledAccel] *= c;  // c * (c P), the entry's s_i s_j
  for (int r = 0; r < 2; ++r) {
    for (int j = 2; j < kJointStates; ++j) {
      const Scalar v = j == kJointUnmodelledAccel ? c * B[r][j] : B[r][j];
      P[r][j] = v;
      P[j][r] = v;
    }
    for (int q = r; q < 2; ++q) {
      Scalar acc = Scalar(0);
      for (int k = 0; k < 4; ++k) acc += B[r][kDense[k]] * F.rows[q][k];
      P[r][q] = acc;
      P[q][r] = acc;
    }
  }
  for (int i = 0; i < kJointStates; ++i) P[i][i] += Q.diagonal[i];
  P[kJointTheta][kJointThetaDot] += Q.theta_thetadot;
  P[kJointThetaDot][kJointTheta] = P[kJointTheta][kJointThetaDot];
}

template <typename Scalar>
void predict_in_place(G7<Scalar>& g, const JointFilterParams<Scalar>& p, Scalar drive, Scalar dt) {
  const Scalar a0 = p.accel_from_theta_per_s2;
  const Scalar a1 = p.accel_from_thetadot_per_s;
  const Scalar ad = p.accel_from_disturbance_per_s2;
  const Scalar h2 = Scalar(0.5) * dt * dt;
  const Scalar G[2] = {h2, dt + a1 * h2};
  const Scalar decay = Scalar(1) - dt / p.unmodelled_accel_time_constant_s;
  // Columns theta, thetadot, d, a_u (kDense).
  const JointTransition<Scalar> F{{{Scalar(1) + a0 * h2, dt + a1 * h2, ad * G[0], G[0]},
                                   {a0 * dt + a0 * a1 * h2, Scalar(1) + a1 * dt + (a0 + a1 * a1) * h2, ad * G[1],
                                    G[1]}},
                                  decay};
  const Scalar theta = g.x[kJointTheta];
  const Scalar rate = g.x[kJointThetaDot];
  const Scalar forcing = drive + ad * g.x[kJointDisturbance] + g.x[kJointUnmodelledAccel];
  g.x[kJointTheta] = F.rows[0][0] * theta + F.rows[0][1] * rate + G[0] * forcing;
  g.x[kJointThetaDot] = F.rows[1][0] * theta + F.rows[1][1] * rate + G[1] * forcing;
  g.x[kJointUnmodelledAccel] *= decay;

  const Scalar qa =
      p.accel_process_noise_rad_per_s2_per_sqrt_Hz * p.accel_process_noise_rad_per_s2_per_sqrt_Hz;
  const Scalar qb = p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s * p.noise.gyro_bias_walk_rad_per_s_per_sqrt_s;
  const Scalar qd = has_disturbance(p) ? p.disturbance_walk_rad_per_sqrt_s * p.disturbance_walk_rad_per_sqrt_s
                                       : Scalar(0);
  const Scalar qu = p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s * p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s;
  const Scalar qf = p.accel_bias_walk_m_per_s2_per_sqrt_s * p.accel_bias_walk_m_per_s2_per_sqrt_s;
  JointProcessNoise<Scalar> Q;
  Q.theta_thetadot = qa * h2;
  Q.diagonal[kJointTheta] =
      qa * dt * dt * dt / Scalar(3) + p.angle_walk_rad_per_sqrt_s * p.angle_walk_rad_per_sqrt_s * dt;
  Q.diagonal[kJointThetaDot] = qa * dt;
  Q.diagonal[kJointBias] = qb * dt;
  Q.diagonal[kJointDisturbance] = qd * dt;
  Q.diagonal[kJointUnmodelledAccel] = qu * dt;
  Q.diagonal[kJointAccelBiasX] = Q.diagonal[kJointAccelBiasY] = qf * dt;
  propagate_joint(g.P, F, Q);
}

template <typename Scalar>
bool inputs_acceptable(const JointFilterParams<Scalar>& p, Scalar drive, Scalar dt) {
  return detail::step_acceptable(dt, p.gates.max_step_s) && std::isfinite(drive);
}

// Gyro: z = thetadot + bias.
template <typename Scalar>
std::uint16_t gyro_update(G7<Scalar>& g, RejectionCounters& rejected, const JointFilterParams<Scalar>& p,
                          float gyro_raw, Scalar dt) {
  const Scalar z = static_cast<Scalar>(gyro_raw);
  if (!std::isfinite(z)) {
    ++rejected.gyro_non_finite;
    return kGyroNonFinite;
  }
  if (std::abs(z) > p.gates.gyro_limit_rad_per_s) {
    ++rejected.gyro_out_of_range;
    return kGyroOutOfRange;
  }
  const Row<Scalar> H{2, {kJointThetaDot, kJointBias}, {Scalar(1), Scalar(1)}};
  const Scalar nu = z - g.x[kJointThetaDot] - g.x[kJointBias];
  const Scalar r = p.noise.gyro_noise_rad_per_s_per_sqrt_Hz * p.noise.gyro_noise_rad_per_s_per_sqrt_Hz / dt;
  const Scalar gate = p.gyro_innovation_gate_chi2 > Scalar(0) ? p.gyro_innovation_gate_chi2 : p.gates.innovation_gate_chi2;
  switch (detail::scalar_update(g, H, nu, r, gate)) {
    case detail::UpdateResult::kApplied:
      return kGyroUsed;
    case detail::UpdateResult::kGated:
      ++rejected.gyro_gated;
      return kGyroGated;
    case detail::UpdateResult::kDegenerate:
      return 0;  // P is broken; the health check repairs it
  }
  return 0;
}

// The accelerometer as the vector it is, one scalar update per axis (sensor frame):
//   f_x = -g sin theta + r thetaddot(x) + b_x,   f_y = g cos theta - r thetadot^2 + b_y.
// Not its angle atan2(-f_x, f_y): the angle throws the norm away, and with it the bias's tangential part. A bias
// fixed in the sensor frame adds the same vector at every pose while gravity turns with the joint, so the norm
// |R' g + b| changes with the angle; the angle alone sees the tangential part b_x as a tilt of b_x / g at every
// pose a symmetric swing visits (+-30 deg: the same apparent offset at both ends), the norm sees it as
// g +- b_x sin 30. With the vector the gyro-measured turn makes both components observable.
template <typename Scalar>
std::uint16_t accel_update(G7<Scalar>& g, RejectionCounters& rejected, const JointFilterParams<Scalar>& p,
                           const ImuSample& imu, Scalar drive, Scalar dt) {
  const Scalar fx = static_cast<Scalar>(imu.accel_x_m_per_s2);
  const Scalar fy = static_cast<Scalar>(imu.accel_y_m_per_s2);
  if (!std::isfinite(fx) || !std::isfinite(fy)) {
    ++rejected.accel_non_finite;
    return kAccelNonFinite;
  }
  const Scalar grav = p.gates.gravity_m_per_s2;
  const Scalar r = p.lever_arm_m;
  const Scalar accel = model_accel(p, g, drive);
  {
    // With the predicted link acceleration and the bias removed, what is left must be gravity.
    const Scalar gx = fx - r * accel - g.x[kJointAccelBiasX];
    const Scalar gy = fy + r * g.x[kJointThetaDot] * g.x[kJointThetaDot] - g.x[kJointAccelBiasY];
    if (std::abs(std::sqrt(gx * gx + gy * gy) - grav) > p.gates.accel_norm_tolerance_m_per_s2) {
      ++rejected.accel_norm_out_of_range;
      return kAccelNormOutOfRange;
    }
  }
  const Scalar sigma_f2 =
      p.noise.accel_noise_m_per_s2_per_sqrt_Hz * p.noise.accel_noise_m_per_s2_per_sqrt_Hz / dt;
  // The tangential axis carries r times the link acceleration the model may miss. A relative error in the
  // model's coefficients scales its two terms, which nearly cancel in quasi-static motion; so the error scales
  // with their magnitudes, not with the (small) net acceleration.
  const Scalar e_prop =
      p.unmodelled_accel_fraction * (std::abs(accel - p.accel_from_thetadot_per_s * g.x[kJointThetaDot]) +
                                     std::abs(p.accel_from_thetadot_per_s * g.x[kJointThetaDot]));
  const Scalar sigma_e2 = p.unmodelled_accel_rad_per_s2 * p.unmodelled_accel_rad_per_s2 + e_prop * e_prop;
  // The bias is learned near rest only (the joint's rate, which the gyro measures, not the model's predicted
  // acceleration, which a model error inflates at rest): in motion the model's errors in the link acceleration
  // would be taken for a bias and, a bias being nearly constant, stay (0.1 deg at rest after 30 % model errors
  // on a linear plant).
  const bool moving = std::abs(g.x[kJointThetaDot]) > p.accel_bias_learning_max_rate_rad_per_s;
  bool frozen[kJointStates] = {};
  frozen[kJointAccelBiasX] = frozen[kJointAccelBiasY] = moving;
  bool used = false, gated = false;
  auto apply = [&](const auto& H, Scalar nu, Scalar var) {
    switch (detail::scalar_update(g, H, nu, var, p.gates.innovation_gate_chi2, frozen)) {
      case detail::UpdateResult::kApplied: used = true; break;
      case detail::UpdateResult::kGated: gated = true; break;
      case detail::UpdateResult::kDegenerate: break;  // P is broken; the health check repairs it
    }
  };
  {
    const auto trig = sin_cos(g.x[kJointTheta]);
    const Row<Scalar> H{
        5,
        {kJointTheta, kJointThetaDot, kJointDisturbance, kJointUnmodelledAccel, kJointAccelBiasX},
        {-grav * trig.cos + r * p.accel_from_theta_per_s2, r * p.accel_from_thetadot_per_s,
         r * p.accel_from_disturbance_per_s2, r, Scalar(1)}};
    const Scalar nu = fx - (-grav * trig.sin + r * accel + g.x[kJointAccelBiasX]);
    apply(H, nu, sigma_f2 + r * r * sigma_e2);
  }
  {
    // After the tangential update: the radial axis is linearized at the corrected state. The centripetal term
    // is a model too (the lever arm, the sensors' delay and bandwidth): in fast motion its error would be read
    // as a bias and a wrong angle (the disturbance impulse's 6 rad/s, r thetadot^2 = 11 m/s^2, left the
    // estimate 1 deg off for 2 s with a 10 % error). So the radial axis counts mostly at low speed.
    const auto trig = sin_cos(g.x[kJointTheta]);
    const Scalar thetadot = g.x[kJointThetaDot];
    const Row<Scalar> H{3,
                        {kJointTheta, kJointThetaDot, kJointAccelBiasY},
                        {-grav * trig.sin, Scalar(-2) * r * thetadot, Scalar(1)}};
    const Scalar nu = fy - (grav * trig.cos - r * thetadot * thetadot + g.x[kJointAccelBiasY]);
    const Scalar e_c = p.centripetal_error_fraction * r * thetadot * thetadot;
    apply(H, nu, sigma_f2 + e_c * e_c);
  }
  if (gated) ++rejected.accel_gated;
  std::uint16_t flags = 0;
  if (used) flags = static_cast<std::uint16_t>(flags | kAccelUsed);
  if (gated) flags = static_cast<std::uint16_t>(flags | kAccelGated);
  return flags;
}

template <typename Scalar>
JointFilterOutput<Scalar> output_of(const JointFilterState<Scalar>& s, std::uint16_t flags) {
  JointFilterOutput<Scalar> out;
  out.theta_rad = s.x(kJointTheta);
  out.thetadot_rad_per_s = s.x(kJointThetaDot);
  out.gyro_bias_rad_per_s = s.x(kJointBias);
  out.disturbance_rad = s.x(kJointDisturbance);
  out.unmodelled_accel_rad_per_s2 = s.x(kJointUnmodelledAccel);
  out.accel_bias_x_m_per_s2 = s.x(kJointAccelBiasX);
  out.accel_bias_y_m_per_s2 = s.x(kJointAccelBiasY);
  out.theta_sigma_rad = std::sqrt(s.P(kJointTheta, kJointTheta));
  out.flags = flags;
  return out;
}

// Stores g into the state if it is healthy; otherwise falls back to the estimate before the step (zero if
// that was corrupt too) with the initial covariance. Returns whether a repair was needed.
template <typename Scalar>
bool commit(JointFilterState<Scalar>& s, const JointFilterParams<Scalar>& p, const G7<Scalar>& g) {
  if (detail::healthy(g)) {
    detail::store(g, s.x, s.P);
    return false;
  }
  if (!s.x.allFinite()) s.x.setZero();
  s.P = initial_covariance(p);
  ++s.rejected.covariance_repairs;
  return true;
}

}  // namespace

template <typename Scalar>
FilterParamsStatus validate(const JointFilterParams<Scalar>& p) {
  FilterParamsStatus status = validate(p.noise);
  if (status != FilterParamsStatus::kOk) return status;
  status = validate(p.gates);
  if (status != FilterParamsStatus::kOk) return status;
  const Scalar values[] = {p.accel_process_noise_rad_per_s2_per_sqrt_Hz,
                           p.unmodelled_accel_rad_per_s2,
                           p.unmodelled_accel_fraction,
                           p.centripetal_error_fraction,
                           p.accel_bias_learning_max_rate_rad_per_s,
                           p.lever_arm_m,
                           p.accel_from_theta_per_s2,
                           p.accel_from_thetadot_per_s,
                           p.accel_from_disturbance_per_s2,
                           p.disturbance_walk_rad_per_sqrt_s,
                           p.initial_disturbance_sigma_rad,
                           p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s,
                           p.unmodelled_accel_time_constant_s,
                           p.initial_accel_bias_sigma_m_per_s2,
                           p.accel_bias_walk_m_per_s2_per_sqrt_s,
                           p.gyro_innovation_gate_chi2,
                           p.angle_walk_rad_per_sqrt_s,
                           p.initial_theta_sigma_rad,
                           p.initial_thetadot_sigma_rad_per_s,
                           p.initial_bias_sigma_rad_per_s};
  for (Scalar v : values) {
    if (!std::isfinite(v)) return FilterParamsStatus::kNonFinite;
  }
  if (p.accel_process_noise_rad_per_s2_per_sqrt_Hz < Scalar(0) || p.unmodelled_accel_rad_per_s2 < Scalar(0) ||
      p.unmodelled_accel_fraction < Scalar(0) || p.centripetal_error_fraction < Scalar(0) ||
      p.accel_bias_learning_max_rate_rad_per_s < Scalar(0) ||
      p.disturbance_walk_rad_per_sqrt_s < Scalar(0) ||
      p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s < Scalar(0) || p.accel_bias_walk_m_per_s2_per_sqrt_s < Scalar(0) ||
      p.angle_walk_rad_per_sqrt_s < Scalar(0)) {
    return FilterParamsStatus::kNegativeProcessNoise;
  }
  if (p.lever_arm_m < Scalar(0)) return FilterParamsStatus::kNegativeLeverArm;
  if (!(p.initial_theta_sigma_rad > Scalar(0)) || !(p.initial_thetadot_sigma_rad_per_s > Scalar(0)) ||
      !(p.initial_bias_sigma_rad_per_s > Scalar(0)) || !(p.initial_disturbance_sigma_rad > Scalar(0)) ||
      !(p.initial_accel_bias_sigma_m_per_s2 > Scalar(0))) {
    return FilterParamsStatus::kNonPositiveInitialSigma;
  }
  // sqrt|a_theta| + |a_thetadot| bounds the magnitude of the eigenvalues of [[0, 1], [a_theta, a_thetadot]].
  const Scalar rho = std::sqrt(std::abs(p.accel_from_theta_per_s2)) + std::abs(p.accel_from_thetadot_per_s);
  if (rho * p.gates.max_step_s > Scalar(0.5)) return FilterParamsStatus::kStepTooLongForModel;
  // a_u needs a spread of its own (a zero walk gives it zero variance and P stops being definite), and it
  // decays by 1 - dt / tau_u per step: tau_u must be well above the longest step.
  if (!(p.unmodelled_accel_walk_rad_per_s2_per_sqrt_s > Scalar(0))) return FilterParamsStatus::kNonPositiveInitialSigma;
  if (!(p.unmodelled_accel_time_constant_s >= Scalar(2) * p.gates.max_step_s)) {
    return FilterParamsStatus::kStepTooLongForModel;
  }
  return FilterParamsStatus::kOk;
}

template <typename Scalar>
JointFilterState<Scalar> joint_filter_reset(const JointFilterParams<Scalar>& params, Scalar theta_rad,
                                            Scalar thetadot_rad_per_s, Scalar gyro_bias_rad_per_s) {
  JointFilterState<Scalar> s;
  s.x.setZero();
  s.x(kJointTheta) = theta_rad;
  s.x(kJointThetaDot) = thetadot_rad_per_s;
  s.x(kJointBias) = gyro_bias_rad_per_s;
  s.P = initial_covariance(params);
  s.rejected = RejectionCounters{};
  return s;
}

template <typename Scalar>
bool joint_filter_predict(JointFilterState<Scalar>& state, const JointFilterParams<Scalar>& params,
                          Scalar drive_rad_per_s2, Scalar dt_s) {
  if (!inputs_acceptable(params, drive_rad_per_s2, dt_s)) {
    ++state.rejected.bad_step;
    return false;
  }
  G7<Scalar> g = detail::load(state.x, state.P);
  predict_in_place(g, params, drive_rad_per_s2, dt_s);
  commit(state, params, g);
  return true;
}

template <typename Scalar>
JointFilterOutput<Scalar> joint_filter_step(JointFilterState<Scalar>& state,
                                            const JointFilterParams<Scalar>& params,
                                            const JointFilterInput<Scalar>& input, Scalar dt_s) {
  const Scalar drive = input.drive_rad_per_s2;
  if (!inputs_acceptable(params, drive, dt_s)) {
    ++state.rejected.bad_step;
    return output_of(state, kStepSkipped);
  }
  G7<Scalar> g = detail::load(state.x, state.P);
  predict_in_place(g, params, drive, dt_s);
  std::uint16_t flags = gyro_update(g, state.rejected, params, input.imu.gyro_z_rad_per_s, dt_s);
  flags = static_cast<std::uint16_t>(flags | accel_update(g, state.rejected, params, input.imu, drive, dt_s));
  // Belt and braces: Joseph updates keep P definite, but a corrupted state handed in must not propagate.
  if (commit(state, params, g)) flags = static_cast<std::uint16_t>(flags | kCovarianceRepaired);
  const bool refused = (flags & (kGyroGated | kAccelGated | kAccelNormOutOfRange)) != 0;
  state.consecutive_refusals = refused ? state.consecutive_refusals + 1 : 0;
  if (params.gate_lockout_steps > 0 && state.consecutive_refusals >= params.gate_lockout_steps) {
    state.P = initial_covariance(params);
    state.consecutive_refusals = 0;
    ++state.rejected.gate_lockout_recoveries;
  }
  return output_of(state, flags);
}

#define SOFTJOINT_INSTANTIATE_JOINT_FILTER(S)                                                        \
  template FilterParamsStatus validate(const JointFilterParams<S>&);                                 \
  template JointFilterState<S> joint_filter_reset(const JointFilterParams<S>&, S, S, S);             \
  template bool joint_filter_predict(JointFilterState<S>&, const JointFilterParams<S>&, S, S);       \
  template JointFilterOutput<S> joint_filter_step(JointFilterState<S>&, const JointFilterParams<S>&, \
                                                  const JointFilterInput<S>&, S);
SOFTJOINT_INSTANTIATE_JOINT_FILTER(float)
SOFTJOINT_INSTANTIATE_JOINT_FILTER(double)
#undef SOFTJOINT_INSTANTIATE_JOINT_FILTER

}  // namespace softjoint::estimation
