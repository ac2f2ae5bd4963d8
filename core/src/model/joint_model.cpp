#include "softjoint/model/joint_model.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

namespace softjoint::model {
namespace {

bool all_finite(const JointParams& p) {
  const double values[] = {p.inertia_kg_m2,      p.damping_Nm_s_per_rad, p.stiffness_Nm_per_rad,
                           p.alpha1_rad,         p.alpha2_rad_per_kPa,   p.alpha3_rad_per_kPa,
                           p.pressure_pole_per_s, p.pressure_gain_per_s};
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// exp(M) by scaling and squaring with a truncated Taylor series. M is scaled until its 1-norm is below 0.5,
// where 16 terms leave a remainder far below double precision.
template <int N>
Eigen::Matrix<double, N, N> matrix_exponential(const Eigen::Matrix<double, N, N>& m) {
  const double norm = m.cwiseAbs().colwise().sum().maxCoeff();
  int squarings = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && squarings < 60) {
    scale *= 0.5;
    ++squarings;
  }
  const Eigen::Matrix<double, N, N> scaled = m * scale;
  Eigen::Matrix<double, N, N> term = Eigen::Matrix<double, N, N>::Identity();
  Eigen::Matrix<double, N, N> sum = term;
  for (int k = 1; k <= 16; ++k) {
    term = term * scaled / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

}  // namespace

ParamsStatus validate(const JointParams& p) {
  if (!all_finite(p)) return ParamsStatus::kNonFinite;
  if (p.inertia_kg_m2 <= 0.0) return ParamsStatus::kNonPositiveInertia;
  if (p.damping_Nm_s_per_rad < 0.0) return ParamsStatus::kNegativeDamping;
  if (p.stiffness_Nm_per_rad <= 0.0) return ParamsStatus::kNonPositiveStiffness;
  if (p.alpha2_rad_per_kPa == 0.0 && p.alpha3_rad_per_kPa == 0.0) return ParamsStatus::kZeroPressureSlopes;
  if (p.alpha2_rad_per_kPa * p.alpha3_rad_per_kPa >= 0.0) return ParamsStatus::kSameSignPressureSlopes;
  if (p.pressure_pole_per_s <= 0.0) return ParamsStatus::kNonPositivePressurePole;
  if (p.pressure_gain_per_s <= 0.0) return ParamsStatus::kNonPositivePressureGain;
  return ParamsStatus::kOk;
}

const char* to_string(ParamsStatus status) {
  switch (status) {
    case ParamsStatus::kOk: return "ok";
    case ParamsStatus::kNonFinite: return "a parameter is NaN or infinite";
    case ParamsStatus::kNonPositiveInertia: return "inertia I must be > 0 kg m^2";
    case ParamsStatus::kNegativeDamping: return "damping K_d must be >= 0 N m s/rad";
    case ParamsStatus::kNonPositiveStiffness: return "stiffness K_s must be > 0 N m/rad";
    case ParamsStatus::kZeroPressureSlopes: return "alpha_2 and alpha_3 are both zero";
    case ParamsStatus::kSameSignPressureSlopes: return "alpha_2 and alpha_3 must have opposite signs";
    case ParamsStatus::kNonPositivePressurePole: return "pressure pole a must be > 0 1/s";
    case ParamsStatus::kNonPositivePressureGain: return "pressure gain b must be > 0 1/s";
  }
  return "unknown";
}

ContinuousModel continuous_model(const JointParams& p, ModelStructure structure) {
  const double ks_over_i = p.stiffness_Nm_per_rad / p.inertia_kg_m2;
  ContinuousModel m;
  m.A.setZero();
  m.B.setZero();
  m.A(kThetaDot, kThetaDot) = -p.damping_Nm_s_per_rad / p.inertia_kg_m2;
  m.A(kTheta, kThetaDot) = 1.0;
  m.A(kP0, kP0) = -p.pressure_pole_per_s;
  m.A(kP1, kP1) = -p.pressure_pole_per_s;
  m.B(kP0, 0) = p.pressure_gain_per_s;
  m.B(kP1, 1) = p.pressure_gain_per_s;
  if (structure == ModelStructure::kPaper) {
    m.A(kThetaDot, kP0) = -ks_over_i * p.alpha2_rad_per_kPa;
    m.A(kThetaDot, kP1) = -ks_over_i * p.alpha3_rad_per_kPa;
    // ERRATA.md item 3: the desired pressures raise theta_e, so the signs are +K_s alpha / I.
    m.B(kThetaDot, 0) = ks_over_i * p.alpha2_rad_per_kPa;
    m.B(kThetaDot, 1) = ks_over_i * p.alpha3_rad_per_kPa;
  } else {
    m.A(kThetaDot, kTheta) = -ks_over_i;
    m.A(kThetaDot, kP0) = ks_over_i * p.alpha2_rad_per_kPa;
    m.A(kThetaDot, kP1) = ks_over_i * p.alpha3_rad_per_kPa;
  }
  return m;
}

namespace {

// left * X = right for X, in place of right: Gaussian elimination with partial pivoting in plain loops. Eigen's
// FullPivLU and 4x4 cofactor inverse cost 2.5 KB of the firmware's flash for this one call (its lu.solve() would
// link malloc). False if left is singular to working precision (a pivot below 1e-12 of the largest entry).
template <int N, int M>
bool solve_in_place(Eigen::Matrix<double, N, N> left, Eigen::Matrix<double, N, M>* right) {
  Eigen::Matrix<double, N, M>& r = *right;
  double scale = 0.0;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) scale = std::fmax(scale, std::fabs(left(i, j)));
  }
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  for (int k = 0; k < N; ++k) {
    int pivot = k;
    for (int i = k + 1; i < N; ++i) {
      if (std::fabs(left(i, k)) > std::fabs(left(pivot, k))) pivot = i;
    }
    if (!(std::fabs(left(pivot, k)) > 1e-12 * scale)) return false;
    if (pivot != k) {
      left.row(k).swap(left.row(pivot));
      r.row(k).swap(r.row(pivot));
    }
    for (int i = 0; i < N; ++i) {
      if (i == k) continue;
      const double f = left(i, k) / left(k, k);
      if (f == 0.0) continue;
      for (int j = k; j < N; ++j) left(i, j) -= f * left(k, j);
      for (int j = 0; j < M; ++j) r(i, j) -= f * r(k, j);
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < M; ++j) r(i, j) /= left(i, i);
  }
  return true;
}

}  // namespace

DiscretizeStatus discretize(const ContinuousModel& model, double dt_s, Discretization method,
                            DiscreteModel<double>* out) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return DiscretizeStatus::kNonPositiveStep;
  const StateMatrix<double> identity = StateMatrix<double>::Identity();
  if (method == Discretization::kTustin) {
    // x[k+1] = (I - A dt/2)^-1 (I + A dt/2) x[k] + (I - A dt/2)^-1 B dt u[k]
    const StateMatrix<double> left = identity - model.A * (0.5 * dt_s);
    Eigen::Matrix<double, kStates, kStates + kInputs> right;
    right.leftCols<kStates>() = identity + model.A * (0.5 * dt_s);
    right.rightCols<kInputs>() = model.B * dt_s;
    if (!solve_in_place(left, &right)) return DiscretizeStatus::kSingular;
    out->Ad = right.leftCols<kStates>();
    out->Bd = right.rightCols<kInputs>();
  } else {
    // exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]; defined although A itself is singular.
    Eigen::Matrix<double, kStates + kInputs, kStates + kInputs> augmented;
    augmented.setZero();
    augmented.topLeftCorner<kStates, kStates>() = model.A * dt_s;
    augmented.topRightCorner<kStates, kInputs>() = model.B * dt_s;
    const auto e = matrix_exponential<kStates + kInputs>(augmented);
    out->Ad = e.topLeftCorner<kStates, kStates>();
    out->Bd = e.topRightCorner<kStates, kInputs>();
  }
  out->dt_s = dt_s;
  return DiscretizeStatus::kOk;
}

bool is_controllable(const StateMatrix<double>& A, const InputMatrix<double>& B, double relative_tol) {
  Eigen::Matrix<double, kStates, kStates * kInputs> c;
  InputMatrix<double> block = B;
  for (int i = 0; i < kStates; ++i) {
    c.block<kStates, kInputs>(0, i * kInputs) = block;
    block = A * block;
  }
  // Rows are scaled to unit norm first so that mixed units (rad against kPa) do not decide the rank.
  for (int r = 0; r < kStates; ++r) {
    const double n = c.row(r).norm();
    if (n == 0.0) return false;
    c.row(r) /= n;
  }
  const StateMatrix<double> gram = c * c.transpose();
  // The Gram matrix is symmetric positive semi-definite, so its singular values are its eigenvalues. Jacobi SVD
  // without QR preconditioner rather than SelfAdjointEigenSolver: the latter's tridiagonalization links malloc.
  const Eigen::JacobiSVD<StateMatrix<double>, Eigen::NoQRPreconditioner> svd(gram);
  const auto& values = svd.singularValues();  // descending
  return values(0) > 0.0 && values(kStates - 1) > relative_tol * relative_tol * values(0);
}

}  // namespace softjoint::model
