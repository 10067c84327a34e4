// The reach posed for the generic iLQR solver (ilqr.hpp): the arm's RK4 step, the reach cost with
// its derivatives, the excitation box (an exterior quadratic penalty in the cost during the
// iterations, a projection at the end: docs/simulation.md, "Why not clamp during the iterations").
#include "maherp/sim/reach.hpp"

#include <algorithm>
#include <cmath>

#include "maherp/sim/ilqr.hpp"

namespace maherp::sim {

using control_matrix = Eigen::Matrix<double, n_control, n_control>;

control control_lower(const arm_model& arm) {
  control lo;
  lo.head<n_muscles>().setZero();
  lo.tail<n_residuals>().setConstant(-arm.parameters().residual_limit);
  return lo;
}

control control_upper(const arm_model& arm) {
  control hi;
  hi.head<n_muscles>().setOnes();
  hi.tail<n_residuals>().setConstant(arm.parameters().residual_limit);
  return hi;
}

reach_cost::reach_cost(const arm_model& arm, const reach_problem& problem)
    : arm_(arm), problem_(problem), lower_(control_lower(arm)), upper_(control_upper(arm)) {}

double reach_cost::limit_penalty(const vec3& q, vec3* gradient, vec3* curvature) const {
  const auto& p = arm_.parameters();
  double m = problem_.weights.limit_margin, total = 0;
  for (int j = 0; j < 3; ++j) {
    double above = q[j] - (p.upper_limit[j] - m), below = (p.lower_limit[j] + m) - q[j];
    double g = 0, c = 0;
    if (above > 0) {
      total += above * above;
      g = 2 * above;
      c = 2;
    } else if (below > 0) {
      total += below * below;
      g = -2 * below;
      c = 2;
    }
    if (gradient) (*gradient)[j] = g;
    if (curvature) (*curvature)[j] = c;
  }
  return total;
}

double reach_cost::running(const state& x, const control& u, const state& rate) const {
  const auto& w = problem_.weights;
  double effort = u.head<n_muscles>().squaredNorm();
  double residual = u.tail<n_residuals>().squaredNorm();
  double smooth = rate.segment<3>(3).squaredNorm();
  double lim = limit_penalty(joint_angles(x), nullptr, nullptr);
  double out = (u - u.cwiseMax(lower_).cwiseMin(upper_)).squaredNorm();
  return problem_.dt * (w.effort * effort + w.residual * residual + w.smoothness * smooth +
                        w.limits * lim + w.bounds * out);
}

double reach_cost::terminal(const state& x) const {
  const auto& w = problem_.weights;
  vec3 q = joint_angles(x);
  double pos = (arm_.wrist(q) - problem_.target).squaredNorm();
  double vel = joint_velocities(x).squaredNorm();
  double acc = w.acceleration > 0 ? arm_.acceleration(x).squaredNorm() : 0.0;
  double lim = limit_penalty(q, nullptr, nullptr);
  return w.position * pos + w.velocity * vel + w.acceleration * acc + w.limits * lim;
}

void reach_cost::running_derivatives(const state& x, const control& u, const state& rate,
                                     const dynamics_jacobian& jac, state& lx, state_matrix& lxx,
                                     control& lu, control_matrix& luu,
                                     Eigen::Matrix<double, n_control, n_state>& lux) const {
  const auto& w = problem_.weights;
  const double dt = problem_.dt;
  vec3 g, c;
  limit_penalty(joint_angles(x), &g, &c);
  lx.setZero();
  lxx.setZero();
  lx.head<3>() = dt * w.limits * g;
  for (int j = 0; j < 3; ++j) lxx(j, j) = dt * w.limits * c[j];
  lu.head<n_muscles>() = 2.0 * dt * w.effort * u.head<n_muscles>();
  lu.tail<n_residuals>() = 2.0 * dt * w.residual * u.tail<n_residuals>();
  luu.setZero();
  for (int i = 0; i < n_muscles; ++i) luu(i, i) = 2.0 * dt * w.effort;
  for (int i = n_muscles; i < n_control; ++i) luu(i, i) = 2.0 * dt * w.residual;
  for (int i = 0; i < n_control; ++i) {
    double excess = u[i] < lower_[i] ? u[i] - lower_[i] : (u[i] > upper_[i] ? u[i] - upper_[i] : 0.0);
    if (excess != 0.0) {
      lu[i] += 2.0 * dt * w.bounds * excess;
      luu(i, i) += 2.0 * dt * w.bounds;
    }
  }
  lux.setZero();
  if (w.smoothness > 0) {
    // Gauss-Newton on dt w_s |qdd(x, u)|^2.
    const double k = 2.0 * dt * w.smoothness;
    const vec3 qdd = rate.segment<3>(3);
    const Eigen::Matrix<double, 3, n_state> ax = jac.fx.block<3, n_state>(3, 0);
    const Eigen::Matrix<double, 3, n_control> au = jac.fu.block<3, n_control>(3, 0);
    lx += k * ax.transpose() * qdd;
    lu += k * au.transpose() * qdd;
    lxx += k * ax.transpose() * ax;
    luu += k * au.transpose() * au;
    lux += k * au.transpose() * ax;
  }
}

void reach_cost::terminal_derivatives(const state& x, state& lx, state_matrix& lxx) const {
  const auto& w = problem_.weights;
  vec3 q = joint_angles(x);
  vec3 e = arm_.wrist(q) - problem_.target;
  mat3 j = arm_.wrist_jacobian(q);
  lx.setZero();
  lxx.setZero();
  lx.head<3>() = 2.0 * w.position * j.transpose() * e;
  lxx.topLeftCorner<3, 3>() = 2.0 * w.position * j.transpose() * j;
  lx.segment<3>(3) += 2.0 * w.velocity * joint_velocities(x);
  lxx.block<3, 3>(3, 3) += 2.0 * w.velocity * mat3::Identity();
  if (w.acceleration > 0) {
    vec3 acc = arm_.acceleration(x);
    Eigen::Matrix<double, 3, n_state> a = arm_.acceleration_jacobian(x);
    lx += 2.0 * w.acceleration * a.transpose() * acc;
    lxx += 2.0 * w.acceleration * a.transpose() * a;
  }
  vec3 g, c;
  limit_penalty(q, &g, &c);
  lx.head<3>() += w.limits * g;
  for (int k = 0; k < 3; ++k) lxx(k, k) += w.limits * c[k];
}

double reach_cost::total(const std::vector<state>& x, const std::vector<control>& u) const {
  double j = 0;
  for (std::size_t k = 0; k < u.size(); ++k) j += running(x[k], u[k], arm_.derivative(x[k], u[k]));
  return j + terminal(x.back());
}

namespace {

// The reach as an iLQR problem: RK4 steps of the arm, the reach cost, the excitation box.
class reach_ilqr_problem {
 public:
  static constexpr int n_x = n_state, n_u = n_control;
  reach_ilqr_problem(const arm_model& arm, const reach_problem& pb, const reach_cost& cost)
      : arm_(arm), pb_(pb), cost_(cost), lower_(control_lower(arm)), upper_(control_upper(arm)) {}
  int steps() const { return pb_.steps; }
  state x0() const { return pb_.x0; }
  state next(int, const state& x, const control& u, double& stage_cost) const {
    state rate;
    state x_next = arm_.step(x, u, pb_.dt, &rate);
    stage_cost = cost_.running(x, u, rate);
    return x_next;
  }
  void linearise(int, const state& x, const control& u, ilqr_linearisation<n_x, n_u>& l) const {
    state rate;
    dynamics_jacobian jac;
    arm_.step(x, u, pb_.dt, l.fx, l.fu, &rate, &jac);
    cost_.running_derivatives(x, u, rate, jac, l.lx, l.lxx, l.lu, l.luu, l.lux);
  }
  double final_cost(const state& x) const { return cost_.terminal(x); }
  void final_derivatives(const state& x, state& lx, state_matrix& lxx) const {
    cost_.terminal_derivatives(x, lx, lxx);
  }
  control lower() const { return lower_; }
  control upper() const { return upper_; }

 private:
  const arm_model& arm_;
  const reach_problem& pb_;
  const reach_cost& cost_;
  control lower_, upper_;
};

void finish(const arm_model& arm, const reach_problem& pb, reach_solution& s) {
  vec3 q = joint_angles(s.x.back());
  s.final_error = (arm.wrist(q) - pb.target).norm();
  s.final_speed = (arm.wrist_jacobian(q) * joint_velocities(s.x.back())).norm();
  const auto& p = arm.parameters();
  double excess = 0;
  for (const state& x : s.x)
    for (int j = 0; j < 3; ++j)
      excess = std::max({excess, x[j] - p.upper_limit[j], p.lower_limit[j] - x[j]});
  s.limit_excess = excess;
  if (!std::isfinite(s.final_error)) s.converged = false;
}

}  // namespace

reach_solution solve_reach(const arm_model& arm, const reach_problem& pb, const solver_options& opt,
                           const reach_solution* warm) {
  reach_cost cost(arm, pb);
  const reach_ilqr_problem problem(arm, pb, cost);
  const int n = pb.steps;
  const bool warm_ok =
      warm && static_cast<int>(warm->u.size()) == n && static_cast<int>(warm->x.size()) == n + 1;
  ilqr_result<n_state, n_control> r;
  if (warm_ok) {
    // The predecessor's locally optimal policy from the new initial state.
    const std::vector<feedback_gain>* K =
        static_cast<int>(warm->K.size()) == n ? &warm->K : nullptr;
    r = solve_ilqr(problem, warm->x, warm->u, K, opt);
  } else {
    // Hold the initial posture: excitations equal to the holding activations.
    const control lo = control_lower(arm), hi = control_upper(arm);
    auto hold = arm.holding_activations(joint_angles(pb.x0), pb.weights.residual);
    control u0;
    u0.head<n_muscles>() = hold.a;
    u0.tail<n_residuals>() = hold.tau_res.cwiseMax(lo.tail<3>()).cwiseMin(hi.tail<3>());
    r = solve_ilqr(problem, std::vector<state>(n + 1, pb.x0), std::vector<control>(n, u0), nullptr,
                   opt);
  }
  reach_solution s;
  s.x = std::move(r.x);
  s.u = std::move(r.u);
  s.K = std::move(r.K);
  s.cost = r.cost;
  s.iterations = r.iterations;
  s.converged = r.converged;
  s.status = std::move(r.status);
  s.bound_violation = r.bound_violation;
  finish(arm, pb, s);
  return s;
}

std::vector<vec3> wrist_path(const arm_model& arm, const reach_solution& s) {
  std::vector<vec3> p;
  p.reserve(s.x.size());
  for (const state& x : s.x) p.push_back(arm.wrist(joint_angles(x)));
  return p;
}

}  // namespace maherp::sim
