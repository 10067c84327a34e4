// Optimal-control reaching: box-constrained iLQR (control-limited DDP) on the muscle-driven arm.
//
// Cost (docs/simulation.md, "The reach"):
//   J = sum_k dt [ w_e sum_m u_m^2 + w_r |tau_res|^2 + w_s |qdd_k|^2 + w_l L(q_k) ]  (Lagrange)
//     + w_p |wrist(q_N) - target|^2 + w_v |qdot_N|^2 + w_acc |qdd_N|^2 + w_l L(q_N)   (Mayer)
// with L the squared excursion beyond the soft joint limits, subject to x_{k+1} = RK4(x_k, u_k),
// excitations in [0, 1] and residual torques in [-tau_max, tau_max].
#pragma once

#include <string>
#include <vector>

#include "maherp/sim/arm.hpp"
#include "maherp/sim/ilqr.hpp"

namespace maherp::sim {

// The sample period of every reach and data set: 250 Hz.
inline constexpr double sample_period = 0.004;  // s

struct reach_weights {
  double effort = 1.0;        // w_e, per s
  double residual = 1.0;      // w_r, per (N m)^2 s
  double smoothness = 1.0e-3;  // w_s, per (rad/s^2)^2 s: joint-acceleration (smoothness) term
  double position = 2.0e5;    // w_p, per m^2
  double velocity = 1.0e2;    // w_v, per (rad/s)^2
  double acceleration = 1.0;  // w_acc, per (rad/s^2)^2: the arm is held still at the end
  double limits = 1.0e4;      // w_l, per rad^2 (s) beyond the soft limits
  double limit_margin = 0.035;  // rad: the soft limits lie this far inside the joint limits
  double bounds = 1.0e4;        // w_b, per unit^2 s of control outside its box
};

struct reach_problem {
  state x0 = state::Zero();
  vec3 target = vec3::Zero();
  int steps = 250;     // controls; the trajectory has steps + 1 samples
  double dt = sample_period;  // s
  reach_weights weights;
};

// solver_options: see ilqr.hpp.

using feedback_gain = Eigen::Matrix<double, n_control, n_state>;

struct reach_solution {
  std::vector<state> x;   // steps + 1 states
  std::vector<control> u;  // steps controls
  std::vector<feedback_gain> K;  // locally optimal feedback u = u_k + K_k (x - x_k)
  double cost = 0;
  int iterations = 0;
  bool converged = false;
  std::string status;        // why the solver stopped
  double final_error = 0;    // m, |wrist(q_N) - target|
  double final_speed = 0;    // m/s, wrist speed at the end
  double limit_excess = 0;   // rad, largest excursion beyond the (hard) joint limits, 0 inside
  double bound_violation = 0;  // largest box violation of the controls before the final clamp
};

// The Lagrange and Mayer terms and their derivatives (Gauss-Newton Hessians).
class reach_cost {
 public:
  reach_cost(const arm_model& arm, const reach_problem& problem);
  // `rate` is f(x, u) (its joint accelerations enter the smoothness term), `jac` its Jacobians.
  double running(const state& x, const control& u, const state& rate) const;
  double terminal(const state& x) const;
  void running_derivatives(const state& x, const control& u, const state& rate,
                           const dynamics_jacobian& jac, state& lx, state_matrix& lxx, control& lu,
                           Eigen::Matrix<double, n_control, n_control>& luu,
                           Eigen::Matrix<double, n_control, n_state>& lux) const;
  void terminal_derivatives(const state& x, state& lx, state_matrix& lxx) const;
  double total(const std::vector<state>& x, const std::vector<control>& u) const;

 private:
  double limit_penalty(const vec3& q, vec3* gradient, vec3* curvature) const;
  const arm_model& arm_;
  const reach_problem& problem_;
  control lower_, upper_;
};

// Control bounds: excitations in [0, 1], residual torques within the model's residual limit.
control control_lower(const arm_model& arm);
control control_upper(const arm_model& arm);

// Solves one reach. With `warm`, the first rollout follows warm's locally optimal feedback policy
// from the new initial state (u = clamp(u_k + K_k (x - x_k))); without it, the controls that hold
// the initial posture. The result always reports convergence and the final error; it is for the
// caller to decide whether to keep it.
reach_solution solve_reach(const arm_model& arm, const reach_problem& problem,
                           const solver_options& options = {}, const reach_solution* warm = nullptr);

// Wrist positions along a solution.
std::vector<vec3> wrist_path(const arm_model& arm, const reach_solution& s);

}  // namespace maherp::sim
