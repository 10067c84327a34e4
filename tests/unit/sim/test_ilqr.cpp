// The generic iLQR solver against the closed-form finite-horizon discrete LQR (backward Riccati
// recursion written here) on a linear system with quadratic cost, with and without an active bound.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#include "maherp/sim/ilqr.hpp"

namespace maherp::sim {
namespace {

constexpr int nx = 4, nu = 2;
using vx_t = Eigen::Matrix<double, nx, 1>;
using vu_t = Eigen::Matrix<double, nu, 1>;
using mxx_t = Eigen::Matrix<double, nx, nx>;
using mxu_t = Eigen::Matrix<double, nx, nu>;
using muu_t = Eigen::Matrix<double, nu, nu>;
using mux_t = Eigen::Matrix<double, nu, nx>;

// A planar point mass (positions, velocities) pushed by two coupled forces, sampled at dt = 0.1 s:
// x_{k+1} = A x_k + B u_k, cost sum 0.5 (x'Qx + u'Ru) + 0.5 x_N' Qf x_N.
struct lq_data {
  mxx_t A, Q, Qf;
  mxu_t B;
  muu_t R;
  vx_t x0;
  int N = 40;
  lq_data() {
    const double dt = 0.1;
    A.setIdentity();
    A.topRightCorner<2, 2>() = dt * Eigen::Matrix2d::Identity();
    Eigen::Matrix2d mix;
    mix << 1.0, 0.3, -0.2, 0.8;
    B.topRows<2>() = 0.5 * dt * dt * mix;
    B.bottomRows<2>() = dt * mix;
    Q.setIdentity();
    Q(0, 1) = Q(1, 0) = 0.2;
    Q.bottomRightCorner<2, 2>() *= 0.1;
    Qf = 100.0 * mxx_t::Identity();
    R << 0.05, 0.01, 0.01, 0.03;
    x0 << 1.0, -0.5, 0.2, 0.3;
  }
  double quadratic_cost(const std::vector<vx_t>& x, const std::vector<vu_t>& u) const {
    double j = 0;
    for (int k = 0; k < N; ++k) j += 0.5 * (x[k].dot(Q * x[k]) + u[k].dot(R * u[k]));
    return j + 0.5 * x[N].dot(Qf * x[N]);
  }
};

// The problem for the solver. With a box, the stage cost carries the exterior penalty
// w_b |u - clamp(u)|^2 that ilqr.hpp expects; inside the box it is the plain quadratic cost.
struct lq_problem {
  static constexpr int n_x = nx, n_u = nu;
  const lq_data& d;
  vu_t lo, hi;
  double w_b = 0;
  int steps() const { return d.N; }
  vx_t x0() const { return d.x0; }
  vx_t next(int, const vx_t& x, const vu_t& u, double& l) const {
    const vu_t out = u - u.cwiseMax(lo).cwiseMin(hi);
    l = 0.5 * (x.dot(d.Q * x) + u.dot(d.R * u)) + w_b * out.squaredNorm();
    return d.A * x + d.B * u;
  }
  void linearise(int, const vx_t& x, const vu_t& u, ilqr_linearisation<nx, nu>& lin) const {
    lin.fx = d.A;
    lin.fu = d.B;
    lin.lx = d.Q * x;
    lin.lxx = d.Q;
    lin.lu = d.R * u;
    lin.luu = d.R;
    lin.lux.setZero();
    for (int i = 0; i < nu; ++i) {
      const double excess = u[i] < lo[i] ? u[i] - lo[i] : (u[i] > hi[i] ? u[i] - hi[i] : 0.0);
      if (excess != 0.0) {
        lin.lu[i] += 2 * w_b * excess;
        lin.luu(i, i) += 2 * w_b;
      }
    }
  }
  double final_cost(const vx_t& x) const { return 0.5 * x.dot(d.Qf * x); }
  void final_derivatives(const vx_t& x, vx_t& lx, mxx_t& lxx) const {
    lx = d.Qf * x;
    lxx = d.Qf;
  }
  vu_t lower() const { return lo; }
  vu_t upper() const { return hi; }
};

// Finite-horizon discrete LQR: P_N = Qf, L_k = (R + B'P B)^-1 B'P A, P = Q + A'P (A - B L_k);
// u_k = -L_k x_k.
std::vector<mux_t> lqr_gains(const lq_data& d) {
  std::vector<mux_t> L(static_cast<std::size_t>(d.N));
  mxx_t P = d.Qf;
  for (int k = d.N - 1; k >= 0; --k) {
    const muu_t S = d.R + d.B.transpose() * P * d.B;
    L[static_cast<std::size_t>(k)] = S.ldlt().solve(d.B.transpose() * P * d.A);
    P = d.Q + d.A.transpose() * P * (d.A - d.B * L[static_cast<std::size_t>(k)]);
    P = 0.5 * (P + P.transpose()).eval();
  }
  return L;
}

// Closed loop u_k = clamp(-L_k x_k) (no clamp for an unbounded box).
void lqr_rollout(const lq_data& d, const std::vector<mux_t>& L, const vu_t& lo, const vu_t& hi,
                 std::vector<vx_t>& x, std::vector<vu_t>& u) {
  x.assign(1, d.x0);
  u.clear();
  for (int k = 0; k < d.N; ++k) {
    u.push_back((-L[static_cast<std::size_t>(k)] * x.back()).cwiseMax(lo).cwiseMin(hi));
    x.push_back(d.A * x.back() + d.B * u.back());
  }
}

const vu_t unbounded = vu_t::Constant(1e300);

TEST(Ilqr, MatchesClosedFormLqrWithoutActiveBounds) {
  const lq_data d;
  const std::vector<mux_t> L = lqr_gains(d);
  std::vector<vx_t> x_lqr;
  std::vector<vu_t> u_lqr;
  lqr_rollout(d, L, -unbounded, unbounded, x_lqr, u_lqr);
  double u_scale = 0;
  for (const vu_t& u : u_lqr) u_scale = std::max(u_scale, u.cwiseAbs().maxCoeff());
  ASSERT_GT(u_scale, 1.0);  // the controls are of order one: 1e-8 below is nearly relative

  const lq_problem pb{d, -unbounded, unbounded, 0.0};
  solver_options opt;
  // No Levenberg-Marquardt damping: on an LQ problem the first backward pass is then the Riccati
  // recursion itself and the full step lands on the optimum (the default mu = 1e-6 biases the first
  // step by about mu / lambda(Quu)).
  opt.mu_initial = 0;
  const auto s = solve_ilqr(pb, std::vector<vx_t>(d.N + 1, vx_t::Zero()),
                            std::vector<vu_t>(d.N, vu_t::Zero()), nullptr, opt);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_GE(s.iterations, 1);
  EXPECT_LE(s.iterations, 2);
  ASSERT_EQ(s.u.size(), u_lqr.size());
  for (int k = 0; k < d.N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    EXPECT_LT((s.u[i] - u_lqr[i]).cwiseAbs().maxCoeff(), 1e-8) << "control " << k;
    EXPECT_LT((s.x[i + 1] - x_lqr[i + 1]).cwiseAbs().maxCoeff(), 1e-8) << "state " << k + 1;
    // The solver's feedback is the LQR gain: u = u_k + K_k (x - x_k) with K_k = -L_k.
    EXPECT_LT((s.K[i] + L[i]).cwiseAbs().maxCoeff(), 1e-6 * (1 + L[i].cwiseAbs().maxCoeff()))
        << "gain " << k;
  }
  const double j_lqr = d.quadratic_cost(x_lqr, u_lqr);
  EXPECT_NEAR(s.cost, j_lqr, 1e-10 * j_lqr);
  EXPECT_EQ(s.bound_violation, 0.0);
}

TEST(Ilqr, ActiveBoundIsRespectedAndBeatsClippedLqr) {
  const lq_data d;
  const std::vector<mux_t> L = lqr_gains(d);
  std::vector<vx_t> x_lqr;
  std::vector<vu_t> u_lqr;
  lqr_rollout(d, L, -unbounded, unbounded, x_lqr, u_lqr);
  // A box at 60% of the largest unconstrained control in each channel: it binds at the start.
  vu_t hi;
  for (int i = 0; i < nu; ++i) {
    double m = 0;
    for (const vu_t& u : u_lqr) m = std::max(m, std::abs(u[i]));
    hi[i] = 0.6 * m;
  }
  const vu_t lo = -hi;

  const lq_problem pb{d, lo, hi, 1e6};
  const auto s = solve_ilqr(pb, std::vector<vx_t>(d.N + 1, vx_t::Zero()),
                            std::vector<vu_t>(d.N, vu_t::Zero()), nullptr, solver_options{});
  ASSERT_TRUE(s.converged) << s.status;
  int at_bound = 0;
  for (const vu_t& u : s.u) {
    EXPECT_TRUE((u.array() >= lo.array()).all() && (u.array() <= hi.array()).all());
    for (int i = 0; i < nu; ++i)
      if (u[i] - lo[i] < 1e-6 || hi[i] - u[i] < 1e-6) ++at_bound;
  }
  EXPECT_GT(at_bound, 0) << "the bound never became active";
  // The kept trajectory is the simulation of the kept controls, and its cost the quadratic one.
  std::vector<vx_t> x{d.x0};
  for (const vu_t& u : s.u) x.push_back(d.A * x.back() + d.B * u);
  for (int k = 0; k <= d.N; ++k)
    EXPECT_LT((x[static_cast<std::size_t>(k)] - s.x[static_cast<std::size_t>(k)]).norm(), 1e-12);
  const double j = d.quadratic_cost(x, s.u);
  EXPECT_NEAR(j, s.cost, 1e-12 * j);

  // No worse than the LQR controls clipped to the box, open loop or closed loop.
  std::vector<vu_t> u_clip;
  for (const vu_t& u : u_lqr) u_clip.push_back(u.cwiseMax(lo).cwiseMin(hi));
  std::vector<vx_t> x_clip{d.x0};
  for (const vu_t& u : u_clip) x_clip.push_back(d.A * x_clip.back() + d.B * u);
  const double j_open = d.quadratic_cost(x_clip, u_clip);
  std::vector<vx_t> x_cl;
  std::vector<vu_t> u_cl;
  lqr_rollout(d, L, lo, hi, x_cl, u_cl);
  const double j_closed = d.quadratic_cost(x_cl, u_cl);
  EXPECT_LE(j, j_open);
  EXPECT_LE(j, j_closed);
  RecordProperty("cost_ilqr", std::to_string(j));
  RecordProperty("cost_clipped_open_loop", std::to_string(j_open));
  RecordProperty("cost_clipped_closed_loop", std::to_string(j_closed));
}

}  // namespace
}  // namespace maherp::sim
