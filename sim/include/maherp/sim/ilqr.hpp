// iLQR for a generic discrete-time optimal control problem with a box on the controls.
//
// Minimises J = sum_{k<N} l(x_k, u_k) + l_N(x_N) subject to x_{k+1} = f(x_k, u_k) (Tassa, Erez &
// Todorov, IROS 2012): Gauss-Newton backward pass (the Riccati-like recursion on the quadratic
// model of the problem), Levenberg-Marquardt regularisation of Quu, backtracking line search on
// the closed-loop rollout u = u_k + alpha k_k + K_k (x - x_k). The control box lower <= u <= upper
// is not imposed during the iterations (the problem's stage cost is expected to penalise excursions
// out of it, so that the rollout matches the quadratic model); at the end the controls are
// projected onto it under the local feedback (docs/simulation.md, "Why not clamp during the
// iterations").
//
// A problem P provides:
//   static constexpr int n_x, n_u;                       state and control sizes
//   int steps() const;                                   N, the number of controls
//   state_t x0() const;                                  initial state
//   state_t next(int k, const state_t& x, const control_t& u, double& stage_cost) const;
//                                                        f(x, u), with l(x, u) in stage_cost
//   void linearise(int k, const state_t& x, const control_t& u, ilqr_linearisation<n_x, n_u>&)
//   const;
//                                                        fx, fu and l's derivatives at (x, u)
//   double final_cost(const state_t& x) const;           l_N(x)
//   void final_derivatives(const state_t& x, state_t& lx, state_matrix_t& lxx) const;
//   control_t lower() const, upper() const;              the control box
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace maherp::sim {

struct solver_options {
  int max_iterations = 150;
  double relative_tolerance = 1e-5;  // converged when the cost improves by less than this fraction
  double gradient_tolerance = 1e-5;  // ... or the feed-forward steps are this small
  double mu_initial = 1e-6;
  double mu_min = 1e-8;
  double mu_max = 1e10;
  // Called after each iteration with (iteration, cost, accepted step or 0, mu), when set.
  std::function<void(int, double, double, double)> trace;
};

// The problem's linear-quadratic model at (x_k, u_k): x_{k+1} ~ fx dx + fu du, and the first and
// second derivatives of the stage cost (second ones may be Gauss-Newton approximations).
template <int NX, int NU>
struct ilqr_linearisation {
  Eigen::Matrix<double, NX, NX> fx;
  Eigen::Matrix<double, NX, NU> fu;
  Eigen::Matrix<double, NX, 1> lx;
  Eigen::Matrix<double, NX, NX> lxx;
  Eigen::Matrix<double, NU, 1> lu;
  Eigen::Matrix<double, NU, NU> luu;
  Eigen::Matrix<double, NU, NX> lux;
};

template <int NX, int NU>
struct ilqr_result {
  using state_t = Eigen::Matrix<double, NX, 1>;
  using control_t = Eigen::Matrix<double, NU, 1>;
  using gain_t = Eigen::Matrix<double, NU, NX>;
  std::vector<state_t> x;    // steps + 1 states
  std::vector<control_t> u;  // steps controls, inside the box
  std::vector<gain_t>
      K;  // locally optimal feedback u = u_k + K_k (x - x_k), from the last backward pass
  double cost = 0;
  int iterations = 0;
  bool converged = false;
  std::string status;          // why the solver stopped
  double bound_violation = 0;  // largest box violation of the controls before the final projection
};

namespace ilqr_detail {

template <class P>
struct workspace {
  static constexpr int nx = P::n_x, nu = P::n_u;
  std::vector<ilqr_linearisation<nx, nu>> lin;
  std::vector<Eigen::Matrix<double, nu, 1>> kff;  // feed-forward steps
  std::vector<Eigen::Matrix<double, nu, nx>> K;
  std::vector<Eigen::Matrix<double, nx, 1>> x_new;
  std::vector<Eigen::Matrix<double, nu, 1>> u_new;
};

// Rolls out u_k = u_ref_k + alpha k_k + K_k (x - x_ref_k) from x0 and returns the cost; infinite
// when the state leaves the finite numbers. Unclamped: the quadratic model then describes the
// rollout (a clamp would cut the feedback that the Riccati step assumed).
template <class P>
double rollout(const P& pb, const std::vector<typename ilqr_result<P::n_x, P::n_u>::state_t>& x_ref,
               const std::vector<typename ilqr_result<P::n_x, P::n_u>::control_t>& u_ref,
               const std::vector<typename ilqr_result<P::n_x, P::n_u>::control_t>* kff,
               const std::vector<typename ilqr_result<P::n_x, P::n_u>::gain_t>* K, double alpha,
               std::vector<typename ilqr_result<P::n_x, P::n_u>::state_t>& x,
               std::vector<typename ilqr_result<P::n_x, P::n_u>::control_t>& u) {
  using control_t = typename ilqr_result<P::n_x, P::n_u>::control_t;
  const int n = pb.steps();
  x.resize(n + 1);
  u.resize(n);
  x[0] = pb.x0();
  double j = 0;
  for (int k = 0; k < n; ++k) {
    control_t uk = u_ref[k];
    if (kff) uk += alpha * (*kff)[k];
    if (K) uk += (*K)[k] * (x[k] - x_ref[k]);
    u[k] = uk;
    double l = 0;
    x[k + 1] = pb.next(k, x[k], uk, l);
    j += l;
    if (!x[k + 1].allFinite()) return std::numeric_limits<double>::infinity();
  }
  return j + pb.final_cost(x[n]);
}

// The backward pass: V(x) ~ V_k + vx dx + dx' vxx dx / 2 from the end; the steps
// k_k = -(Quu + mu I)^-1 Qu and gains K_k = -(Quu + mu I)^-1 Qux, and the expected reduction
// dv1 alpha + dv2 alpha^2. False when Quu + mu I is not positive definite somewhere.
template <class P>
bool backward(const P& pb, const std::vector<typename ilqr_result<P::n_x, P::n_u>::state_t>& x,
              double mu, workspace<P>& ws, double& dv1, double& dv2) {
  constexpr int nx = P::n_x, nu = P::n_u;
  using state_t = Eigen::Matrix<double, nx, 1>;
  using control_t = Eigen::Matrix<double, nu, 1>;
  using state_matrix_t = Eigen::Matrix<double, nx, nx>;
  using control_matrix_t = Eigen::Matrix<double, nu, nu>;
  using input_matrix_t = Eigen::Matrix<double, nx, nu>;
  using gain_t = Eigen::Matrix<double, nu, nx>;
  const int n = pb.steps();
  state_t vx;
  state_matrix_t vxx;
  pb.final_derivatives(x[n], vx, vxx);
  dv1 = dv2 = 0;
  for (int k = n - 1; k >= 0; --k) {
    const ilqr_linearisation<nx, nu>& l = ws.lin[k];
    const state_matrix_t& fx = l.fx;
    const input_matrix_t& fu = l.fu;
    const state_matrix_t vxx_fx = vxx * fx;
    const input_matrix_t vxx_fu = vxx * fu;
    const state_t qx = l.lx + fx.transpose() * vx;
    const control_t qu = l.lu + fu.transpose() * vx;
    const state_matrix_t qxx = l.lxx + fx.transpose() * vxx_fx;
    const control_matrix_t quu = l.luu + fu.transpose() * vxx_fu;
    const gain_t qux = l.lux + fu.transpose() * vxx_fx;
    control_matrix_t quu_reg = quu;
    quu_reg.diagonal().array() += mu;
    Eigen::LLT<control_matrix_t> llt(quu_reg);
    if (llt.info() != Eigen::Success) return false;
    const control_t kk = -llt.solve(qu);
    const gain_t K = -llt.solve(qux);
    ws.kff[k] = kk;
    ws.K[k] = K;
    dv1 += kk.dot(qu);
    dv2 += 0.5 * kk.dot(quu * kk);
    vx = qx + K.transpose() * (quu * kk) + K.transpose() * qu + qux.transpose() * kk;
    vxx = qxx + K.transpose() * quu * K + K.transpose() * qux + qux.transpose() * K;
    vxx = 0.5 * (vxx + vxx.transpose()).eval();
  }
  return true;
}

}  // namespace ilqr_detail

// Solves the problem from the first rollout u = u_ref_k + K_ref_k (x - x_ref_k) (K_ref may be
// null: then u = u_ref and x_ref is not used). The result always says whether it converged and why
// it stopped; its controls are inside the box.
template <class P>
ilqr_result<P::n_x, P::n_u> solve_ilqr(
    const P& pb, const std::vector<typename ilqr_result<P::n_x, P::n_u>::state_t>& x_ref,
    const std::vector<typename ilqr_result<P::n_x, P::n_u>::control_t>& u_ref,
    const std::vector<typename ilqr_result<P::n_x, P::n_u>::gain_t>* K_ref,
    const solver_options& opt) {
  constexpr int nx = P::n_x, nu = P::n_u;
  using result = ilqr_result<nx, nu>;
  using control_t = typename result::control_t;
  const int n = pb.steps();
  const control_t lo = pb.lower(), hi = pb.upper();
  ilqr_detail::workspace<P> ws;
  ws.lin.resize(n);
  ws.kff.assign(n, control_t::Zero());
  ws.K.assign(n, result::gain_t::Zero());

  result s;
  double j = ilqr_detail::rollout(pb, x_ref, u_ref, nullptr, K_ref, 0.0, s.x, s.u);
  if (!std::isfinite(j)) {
    s.status = "initial rollout diverged";
    s.cost = j;
    return s;
  }

  double mu = opt.mu_initial, delta = 1.0;
  constexpr double delta0 = 1.6;
  static constexpr std::array<double, 11> alphas = {
      1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.0156, 0.00781, 0.00391, 0.00195, 0.000977};
  bool relinearise = true;
  s.status = "iteration limit reached";
  int iter = 0;
  for (; iter < opt.max_iterations; ++iter) {
    if (relinearise) {
      for (int k = 0; k < n; ++k) pb.linearise(k, s.x[k], s.u[k], ws.lin[k]);
      relinearise = false;
    }
    double dv1 = 0, dv2 = 0;
    bool ok = false;
    while (!ok) {
      ok = ilqr_detail::backward(pb, s.x, mu, ws, dv1, dv2);
      if (!ok) {
        delta = std::max(delta0, delta * delta0);
        mu = std::max(opt.mu_min, mu * delta);
        if (mu > opt.mu_max) break;
      }
    }
    if (!ok) {
      s.status = "regularisation limit reached in the backward pass";
      break;
    }
    // Feed-forward size relative to the controls (Tassa 2012's stopping test).
    double gnorm = 0;
    for (int k = 0; k < n; ++k)
      gnorm += (ws.kff[k].array().abs() / (s.u[k].array().abs() + 1.0)).maxCoeff();
    gnorm /= n;
    if (gnorm < opt.gradient_tolerance && mu < 1e-5) {
      s.converged = true;
      s.status = "converged (small steps)";
      break;
    }
    bool accepted = false;
    double j_new = j, step_taken = 0;
    for (double alpha : alphas) {
      step_taken = alpha;
      j_new = ilqr_detail::rollout(pb, s.x, s.u, &ws.kff, &ws.K, alpha, ws.x_new, ws.u_new);
      double expected = -(alpha * dv1 + alpha * alpha * dv2);
      double actual = j - j_new;
      double z = expected > 0 ? actual / expected : (actual > 0 ? 1.0 : -1.0);
      if (std::isfinite(j_new) && z > 1e-4) {
        accepted = true;
        break;
      }
    }
    if (opt.trace) opt.trace(iter, accepted ? j_new : j, accepted ? step_taken : 0.0, mu);
    if (accepted) {
      double improvement = j - j_new;
      std::swap(s.x, ws.x_new);
      std::swap(s.u, ws.u_new);
      j = j_new;
      relinearise = true;
      delta = std::min(1.0 / delta0, delta / delta0);
      mu = mu * delta;
      if (mu < opt.mu_min) mu = 0;
      if (improvement < opt.relative_tolerance * std::abs(j)) {
        s.converged = true;
        s.status = "converged (small improvement)";
        ++iter;
        break;
      }
    } else {
      delta = std::max(delta0, delta * delta0);
      mu = std::max(opt.mu_min, mu * delta);
      if (mu > opt.mu_max) {
        // No step improves the cost even with strong regularisation: a local optimum to
        // numerical precision when the expected reduction is negligible.
        double expected = -(dv1 + dv2);
        if (expected < opt.relative_tolerance * std::abs(j)) {
          s.converged = true;
          s.status = "converged (no improving step)";
        } else {
          s.status = "line search failed";
        }
        break;
      }
    }
  }
  s.iterations = iter;

  // Projection onto the box: the kept trajectory is the simulation of the clamped controls, under
  // the local feedback so that the clamp does not let an unstable system drift.
  double violation = 0;
  for (int k = 0; k < n; ++k)
    violation =
        std::max(violation, (s.u[k].cwiseMax(lo).cwiseMin(hi) - s.u[k]).cwiseAbs().maxCoeff());
  s.bound_violation = violation;
  if (violation > 0) {
    auto& x = ws.x_new;
    auto& u = ws.u_new;
    x.resize(n + 1);
    u.resize(n);
    x[0] = pb.x0();
    j = 0;
    for (int k = 0; k < n; ++k) {
      u[k] = (s.u[k] + ws.K[k] * (x[k] - s.x[k])).cwiseMax(lo).cwiseMin(hi);
      double l = 0;
      x[k + 1] = pb.next(k, x[k], u[k], l);
      j += l;
    }
    j += pb.final_cost(x[n]);
    std::swap(s.x, x);
    std::swap(s.u, u);
  }
  s.cost = j;
  s.K = std::move(ws.K);
  return s;
}

}  // namespace maherp::sim
