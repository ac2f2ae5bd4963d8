#pragma once
// The slow, exact reference for the MPC solver: written independently of core/control/mpc so that it can prove
// the fast solver right. Double precision, dense, heap-allocating (tests and benchmarks only).
//
// - The condensed matrices come from simulating the model with unit inputs (superposition), not from the
//   solver's impulse-response algebra.
// - The soft angle limit is the textbook slack form: one slack s_k >= 0 per stage with theta_k - s_k <= theta_max
//   and theta_min <= theta_k + s_k, cost rho_theta s_k; this equals the L1 penalty the solver uses.
// - A primal-dual interior point method (Mehrotra predictor-corrector) solves it to ~1e-11, and kkt_residuals()
//   checks the answer: stationarity, primal feasibility, dual feasibility and complementarity.

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "softjoint/control/mpc/mpc_types.hpp"
#include "softjoint/model/joint_model.hpp"

namespace softjoint::mpc_test {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Problem {
  model::DiscreteModel<double> model;
  control::mpc::MpcWeights weights;
  control::mpc::MpcLimits limits;
  int horizon = 20;
  model::StateVector<double> x0;
  model::InputVector<double> previous_input;  // P_D[-1] as given (may lie outside the box)
  std::vector<control::mpc::StageReference<double>> reference;  // stages 1..T
};

// P_D[-1] as the problem treats it: within one step of the box (see mpc_solver.hpp).
inline model::InputVector<double> effective_previous_input(const Problem& p) {
  const double lo = p.limits.pressure_min_kPa - p.limits.pressure_step_max_kPa;
  const double hi = p.limits.pressure_max_kPa + p.limits.pressure_step_max_kPa;
  return p.previous_input.cwiseMax(lo).cwiseMin(hi);
}

// Eq. 12 + the exact penalty + the optional input-rate term, by plain simulation. inputs: 2 x T, kPa.
inline double evaluate_cost(const Problem& p, const MatrixXd& inputs) {
  const auto& w = p.weights;
  model::StateVector<double> x = p.x0;
  model::InputVector<double> last = effective_previous_input(p);
  double cost = 0.0;
  for (int k = 0; k < p.horizon; ++k) {
    const model::InputVector<double> u = inputs.col(k);
    x = p.model.Ad * x + p.model.Bd * u;
    const bool terminal = (k + 1 == p.horizon);
    const double qa = w.angle_per_rad2 + (terminal ? w.terminal_angle_per_rad2 : 0.0);
    const double rv = w.velocity_per_rad2_s2 + (terminal ? w.terminal_velocity_per_rad2_s2 : 0.0);
    const double sp = w.pressure_per_kPa2 + (terminal ? w.terminal_pressure_per_kPa2 : 0.0);
    const auto& r = p.reference[static_cast<size_t>(k)];
    const double ea = r.theta_goal_rad - x(model::kTheta);
    const double e0 = x(model::kP0) - r.pressure_target0_kPa;
    const double e1 = x(model::kP1) - r.pressure_target1_kPa;
    cost += qa * ea * ea + rv * x(model::kThetaDot) * x(model::kThetaDot) + sp * (e0 * e0 + e1 * e1);
    cost += w.angle_violation_per_rad * (std::max(0.0, x(model::kTheta) - p.limits.theta_max_rad) +
                                         std::max(0.0, p.limits.theta_min_rad - x(model::kTheta)));
    cost += w.input_rate_per_kPa2 * (u - last).squaredNorm();
    last = u;
  }
  return cost;
}

// Largest violation of the hard input constraints (kPa), rate measured from effective_previous_input().
inline double hard_constraint_violation(const Problem& p, const MatrixXd& inputs) {
  double worst = 0.0;
  model::InputVector<double> last = effective_previous_input(p);
  for (int k = 0; k < p.horizon; ++k) {
    for (int i = 0; i < model::kInputs; ++i) {
      const double u = inputs(i, k);
      worst = std::max(worst, p.limits.pressure_min_kPa - u);
      worst = std::max(worst, u - p.limits.pressure_max_kPa);
      worst = std::max(worst, std::abs(u - last(i)) - p.limits.pressure_step_max_kPa);
    }
    last = inputs.col(k);
  }
  return worst;
}

// min 1/2 v' P v + c' v  s.t.  G v <= h
struct DenseQp {
  MatrixXd P;
  VectorXd c;
  MatrixXd G;
  VectorXd h;
  double constant = 0.0;  // objective offset, so that objective(v) equals the MPC cost
};

struct QpResult {
  VectorXd v;   // primal
  VectorXd z;   // multipliers of G v <= h
  int iterations = 0;
  bool converged = false;
};

struct KktResiduals {
  double stationarity;         // ||P v + c + G' z||_inf
  double primal_infeasibility; // max(G v - h)_+
  double dual_infeasibility;   // max(-z)_+
  double complementarity;      // max |z_i (h - G v)_i|
};

inline KktResiduals kkt_residuals(const DenseQp& qp, const QpResult& r) {
  const VectorXd slack = qp.h - qp.G * r.v;
  KktResiduals k;
  k.stationarity = (qp.P * r.v + qp.c + qp.G.transpose() * r.z).lpNorm<Eigen::Infinity>();
  k.primal_infeasibility = std::max(0.0, (-slack).maxCoeff());
  k.dual_infeasibility = std::max(0.0, (-r.z).maxCoeff());
  k.complementarity = (r.z.array() * slack.array()).abs().maxCoeff();
  return k;
}

// Mehrotra predictor-corrector on the normal equations (P + G' diag(z/s) G) dv = ...
inline QpResult solve_dense_qp(const DenseQp& qp, double tol = 1e-11, int max_iterations = 100) {
  const Eigen::Index n = qp.P.rows();
  const Eigen::Index m = qp.G.rows();
  QpResult r;
  r.v = VectorXd::Zero(n);
  VectorXd s = (qp.h - qp.G * r.v).cwiseMax(1.0);
  r.z = VectorXd::Ones(m);
  const double scale = 1.0 + std::max(qp.c.lpNorm<Eigen::Infinity>(), qp.h.lpNorm<Eigen::Infinity>());
  for (int it = 1; it <= max_iterations; ++it) {
    r.iterations = it;
    const VectorXd rd = qp.P * r.v + qp.c + qp.G.transpose() * r.z;
    const VectorXd rp = qp.G * r.v + s - qp.h;
    const double mu = s.dot(r.z) / static_cast<double>(m);
    if (rd.lpNorm<Eigen::Infinity>() < tol * scale && rp.lpNorm<Eigen::Infinity>() < tol * scale && mu < tol) {
      r.converged = true;
      return r;
    }
    const VectorXd w = r.z.cwiseQuotient(s);
    const MatrixXd normal = qp.P + qp.G.transpose() * w.asDiagonal() * qp.G;
    const Eigen::LDLT<MatrixXd> ldlt(normal);
    auto direction = [&](const VectorXd& rc, VectorXd* dv, VectorXd* dz, VectorXd* ds) {
      const VectorXd rhs = -rd - qp.G.transpose() * (w.cwiseProduct(rp) - rc.cwiseQuotient(s));
      *dv = ldlt.solve(rhs);
      *dz = w.cwiseProduct(qp.G * *dv + rp) - rc.cwiseQuotient(s);
      *ds = -(rc + s.cwiseProduct(*dz)).cwiseQuotient(r.z);
    };
    auto max_step = [](const VectorXd& x, const VectorXd& dx) {
      double a = 1.0;
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        if (dx(i) < 0.0) a = std::min(a, -x(i) / dx(i));
      }
      return a;
    };
    VectorXd dv, dz, ds;
    const VectorXd sz = s.cwiseProduct(r.z);
    direction(sz, &dv, &dz, &ds);
    const double a_aff = std::min(max_step(s, ds), max_step(r.z, dz));
    const double mu_aff = (s + a_aff * ds).dot(r.z + a_aff * dz) / static_cast<double>(m);
    const double sigma = std::pow(mu_aff / mu, 3.0);
    const VectorXd rc = sz + ds.cwiseProduct(dz) - VectorXd::Constant(m, sigma * mu);
    direction(rc, &dv, &dz, &ds);
    const double a = std::min(1.0, 0.995 * std::min(max_step(s, ds), max_step(r.z, dz)));
    r.v += a * dv;
    r.z += a * dz;
    s += a * ds;
  }
  return r;
}

// The MPC problem as a dense QP in v = [u / p_scale (2T); slack s (T)], cost divided by `cost_scale`.
struct CondensedProblem {
  DenseQp qp;
  double pressure_scale;  // kPa per unit of v
  double cost_scale;      // objective(v) * cost_scale = MPC cost
};

inline CondensedProblem condense(const Problem& p) {
  const int T = p.horizon;
  const int nu = 2 * T;
  const int n = nu + T;
  // x_k = x_free_k + Gamma_k u: columns of Gamma by simulating unit inputs from rest.
  MatrixXd gamma = MatrixXd::Zero(4 * T, nu);
  for (int j = 0; j < nu; ++j) {
    model::StateVector<double> x = model::StateVector<double>::Zero();
    for (int k = 0; k < T; ++k) {
      model::InputVector<double> u = model::InputVector<double>::Zero();
      if (k == j / 2) u(j % 2) = 1.0;
      x = p.model.Ad * x + p.model.Bd * u;
      gamma.block<4, 1>(4 * k, j) = x;
    }
  }
  VectorXd target(4 * T), weight(4 * T), free(4 * T);
  model::StateVector<double> x = p.x0;
  const auto& w = p.weights;
  for (int k = 0; k < T; ++k) {
    x = p.model.Ad * x;
    free.segment<4>(4 * k) = x;
    const auto& r = p.reference[static_cast<size_t>(k)];
    target.segment<4>(4 * k) << 0.0, r.theta_goal_rad, r.pressure_target0_kPa, r.pressure_target1_kPa;
    const bool terminal = (k + 1 == T);
    weight.segment<4>(4 * k) << w.velocity_per_rad2_s2 + (terminal ? w.terminal_velocity_per_rad2_s2 : 0.0),
        w.angle_per_rad2 + (terminal ? w.terminal_angle_per_rad2 : 0.0),
        w.pressure_per_kPa2 + (terminal ? w.terminal_pressure_per_kPa2 : 0.0),
        w.pressure_per_kPa2 + (terminal ? w.terminal_pressure_per_kPa2 : 0.0);
  }
  // Differences: du = Dm u - e0 u_prev
  MatrixXd dm = MatrixXd::Identity(nu, nu);
  for (int i = 2; i < nu; ++i) dm(i, i - 2) = -1.0;
  const model::InputVector<double> up = effective_previous_input(p);
  VectorXd dprev = VectorXd::Zero(nu);
  dprev.head<2>() = up;

  const double ps = 0.5 * (p.limits.pressure_max_kPa - p.limits.pressure_min_kPa);
  // Cost in kPa: (free + Gamma u - target)' W (...) + wdu |Dm u - dprev|^2 + pen * sum s
  MatrixXd h_u = 2.0 * gamma.transpose() * weight.asDiagonal() * gamma +
                 2.0 * w.input_rate_per_kPa2 * dm.transpose() * dm;
  VectorXd g_u = 2.0 * gamma.transpose() * weight.asDiagonal() * (free - target) -
                 2.0 * w.input_rate_per_kPa2 * dm.transpose() * dprev;
  const double constant = (free - target).dot(weight.asDiagonal() * (free - target)) +
                          w.input_rate_per_kPa2 * dprev.squaredNorm();
  const double cs = std::max(1e-12, (h_u.diagonal() * ps * ps).maxCoeff());

  CondensedProblem out;
  out.pressure_scale = ps;
  out.cost_scale = cs;
  DenseQp& qp = out.qp;
  qp.P = MatrixXd::Zero(n, n);
  qp.P.topLeftCorner(nu, nu) = h_u * (ps * ps / cs);
  qp.c = VectorXd::Zero(n);
  qp.c.head(nu) = g_u * (ps / cs);
  qp.c.tail(T).setConstant(w.angle_violation_per_rad / cs);
  qp.constant = constant / cs;

  const int m = 4 * nu + 3 * T;
  qp.G = MatrixXd::Zero(m, n);
  qp.h = VectorXd::Zero(m);
  int row = 0;
  const double dp = p.limits.pressure_step_max_kPa;
  for (int i = 0; i < nu; ++i) {
    qp.G(row, i) = 1.0;  qp.h(row++) = p.limits.pressure_max_kPa / ps;
    qp.G(row, i) = -1.0; qp.h(row++) = -p.limits.pressure_min_kPa / ps;
    qp.G.block(row, 0, 1, nu) = dm.row(i);  qp.h(row++) = (dp + dprev(i)) / ps;
    qp.G.block(row, 0, 1, nu) = -dm.row(i); qp.h(row++) = (dp - dprev(i)) / ps;
  }
  for (int k = 0; k < T; ++k) {
    const Eigen::RowVectorXd theta_row = gamma.row(4 * k + 1) * ps;
    const double theta_free = free(4 * k + 1);
    qp.G.block(row, 0, 1, nu) = theta_row;  qp.G(row, nu + k) = -1.0;
    qp.h(row++) = p.limits.theta_max_rad - theta_free;
    qp.G.block(row, 0, 1, nu) = -theta_row; qp.G(row, nu + k) = -1.0;
    qp.h(row++) = theta_free - p.limits.theta_min_rad;
    qp.G(row, nu + k) = -1.0;               qp.h(row++) = 0.0;
  }
  return out;
}

struct ReferenceSolution {
  MatrixXd inputs;     // 2 x T, kPa
  double objective;    // MPC cost (evaluate_cost of inputs)
  KktResiduals kkt;
  bool converged;
  int iterations;
};

inline ReferenceSolution solve_reference(const Problem& p) {
  const CondensedProblem cp = condense(p);
  const QpResult r = solve_dense_qp(cp.qp);
  ReferenceSolution out;
  out.inputs = MatrixXd(2, p.horizon);
  for (int k = 0; k < p.horizon; ++k) out.inputs.col(k) = r.v.segment<2>(2 * k) * cp.pressure_scale;
  out.objective = evaluate_cost(p, out.inputs);
  out.kkt = kkt_residuals(cp.qp, r);
  out.converged = r.converged;
  out.iterations = r.iterations;
  return out;
}

}  // namespace softjoint::mpc_test
