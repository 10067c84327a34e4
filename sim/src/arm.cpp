// The arm model of docs/simulation.md: closed-form Lagrangian dynamics of two segments on a
// yaw-pitch-pitch chain, six lumped muscles, smooth first-order activation dynamics, RK4.
#include "maherp/sim/arm.hpp"

#include <cmath>
#include <numbers>

#include "maherp/sim/box_qp.hpp"
#include "maherp/sim/dual.hpp"

namespace maherp::sim {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

// The rigid-body terms of M(q) qdd + c(q, qdot) + g(q) = tau for the yaw-pitch-pitch chain.
// M is block diagonal: M = [[M11, 0, 0], [0, M22, M23], [0, M23, M33]] (derivation in the docs).
template <class T>
struct rigid_body {
  T m11, m22, m23, m33;
  T c[3];
  T g[3];
};

template <class T>
rigid_body<T> rigid_body_terms(const arm_parameters& p, const T* q, const T* qd) {
  using std::cos;
  using std::sin;
  const double m1 = p.upper_arm.mass, r1 = p.upper_arm.com, l1 = p.upper_arm.length;
  const double it1 = p.upper_arm.inertia_transverse, il1 = p.upper_arm.inertia_longitudinal;
  const double m2 = p.forearm.mass, r2 = p.forearm.com;
  const double it2 = p.forearm.inertia_transverse, il2 = p.forearm.inertia_longitudinal;
  T s2 = sin(q[1]), c2 = cos(q[1]);
  T q23 = q[1] + q[2];
  T s23 = sin(q23), c23 = cos(q23);
  T s3 = sin(q[2]), c3 = cos(q[2]);
  // Horizontal distance of the forearm's centre of mass from the z axis, in the arm's plane.
  T x2 = l1 * s2 + r2 * s23;
  rigid_body<T> b;
  const double k1 = m1 * r1 * r1 + it1;
  b.m11 = k1 * s2 * s2 + il1 * c2 * c2 + m2 * x2 * x2 + it2 * s23 * s23 + il2 * c23 * c23;
  b.m22 = k1 + m2 * (l1 * l1 + r2 * r2 + 2.0 * l1 * r2 * c3) + it2;
  b.m23 = m2 * (r2 * r2 + l1 * r2 * c3) + it2;
  b.m33 = T(m2 * r2 * r2 + it2);
  // dM11/dq2 and dM11/dq3.
  T a2 = 2.0 * (k1 - il1) * s2 * c2 + 2.0 * m2 * x2 * (l1 * c2 + r2 * c23) +
         2.0 * (it2 - il2) * s23 * c23;
  T a3 = 2.0 * m2 * x2 * r2 * c23 + 2.0 * (it2 - il2) * s23 * c23;
  T h = m2 * l1 * r2 * s3;
  // c = Mdot qdot - 1/2 d(qdot' M qdot)/dq.
  b.c[0] = a2 * qd[0] * qd[1] + a3 * qd[0] * qd[2];
  b.c[1] = -h * (2.0 * qd[1] * qd[2] + qd[2] * qd[2]) - 0.5 * a2 * qd[0] * qd[0];
  b.c[2] = h * qd[1] * qd[1] - 0.5 * a3 * qd[0] * qd[0];
  // g = dV/dq with V = -g (m1 r1 cos q2 + m2 (l1 cos q2 + r2 cos(q2 + q3))).
  b.g[0] = T(0.0);
  b.g[1] = p.gravity * (m1 * r1 * s2 + m2 * (l1 * s2 + r2 * s23));
  b.g[2] = p.gravity * m2 * r2 * s23;
  return b;
}

// Force-length factor f_L = exp(-(l~ - 1)^2 / gamma) (Thelen 2003) of a muscle whose normalised
// fibre length l~ lies `stretch` = l~ - 1 from its optimum; T is double or a dual number.
template <class T>
T force_length_factor(const T& stretch, double width) {
  using std::exp;
  return exp(-(stretch * stretch) / width);
}

// Muscle joint torques: tau_j = sum_m R(j,m) a_m F_max,m f_L(l~_m(q)) (rigid tendon).
template <class T>
void muscle_torque_t(const arm_parameters& p, const T* q, const double* a, T* tau) {
  for (int j = 0; j < 3; ++j) tau[j] = T(0.0);
  for (int m = 0; m < n_muscles; ++m) {
    T shortening = T(0.0);
    for (int j = 0; j < 3; ++j) shortening += p.moment_arm(j, m) * (q[j] - p.optimal_posture[j]);
    T stretch = -shortening / p.muscles[m].optimal_length;  // l~ - 1
    T force = a[m] * p.muscles[m].max_force * force_length_factor(stretch, p.force_length_width);
    for (int j = 0; j < 3; ++j)
      if (p.moment_arm(j, m) != 0.0) tau[j] += p.moment_arm(j, m) * force;
  }
}

// qdd = M^-1 (tau - c - g - D qdot), using the block structure of M.
template <class T>
void acceleration_t(const arm_parameters& p, const T* q, const T* qd, const T* tau, T* qdd) {
  rigid_body<T> b = rigid_body_terms(p, q, qd);
  T rhs[3];
  for (int j = 0; j < 3; ++j) rhs[j] = tau[j] - b.c[j] - b.g[j] - p.damping[j] * qd[j];
  qdd[0] = rhs[0] / b.m11;
  T det = b.m22 * b.m33 - b.m23 * b.m23;
  qdd[1] = (b.m33 * rhs[1] - b.m23 * rhs[2]) / det;
  qdd[2] = (b.m22 * rhs[2] - b.m23 * rhs[1]) / det;
}

// Smooth switch between the activation and deactivation time constants
// (after De Groote et al. 2016): adot = (u - a) (s / tau_act + (1 - s) / tau_deact),
// s = (1 + tanh(b (u - a))) / 2. Returns adot and d adot / d(u - a).
struct activation_eval {
  double rate;
  double slope;
};
activation_eval activation_eval_at(const arm_parameters& p, double u, double a) {
  double d = u - a;
  double t = std::tanh(p.activation_smoothing * d);
  double s = 0.5 * (1.0 + t);
  double inv_a = 1.0 / p.activation_time, inv_d = 1.0 / p.deactivation_time;
  double k = s * inv_a + (1.0 - s) * inv_d;
  double dk = (inv_a - inv_d) * 0.5 * p.activation_smoothing * (1.0 - t * t);
  return {d * k, k + d * dk};
}

}  // namespace

arm_parameters arm_parameters::standard(double body_mass) {
  arm_parameters p;
  // Winter (2009), Table 4.1: mass fraction, centre of mass and radius of gyration about it
  // (fractions of the segment length); longitudinal radii of gyration after de Leva (1996).
  const double l1 = 0.30, l2 = 0.33;
  p.upper_arm.length = l1;
  p.upper_arm.mass = 0.028 * body_mass;
  p.upper_arm.com = 0.436 * l1;
  p.upper_arm.inertia_transverse = p.upper_arm.mass * std::pow(0.322 * l1, 2);
  p.upper_arm.inertia_longitudinal = p.upper_arm.mass * std::pow(0.158 * l1, 2);
  p.forearm.length = l2;
  p.forearm.mass = 0.022 * body_mass;  // forearm and hand
  p.forearm.com = 0.682 * l2;
  p.forearm.inertia_transverse = p.forearm.mass * std::pow(0.468 * l2, 2);
  p.forearm.inertia_longitudinal = p.forearm.mass * std::pow(0.121 * l2, 2);
  p.gravity = 9.81;
  p.damping = vec3(0.05, 0.05, 0.05);
  p.lower_limit = vec3(-90.0 * deg, -40.0 * deg, 0.0 * deg);
  p.upper_limit = vec3(45.0 * deg, 160.0 * deg, 160.0 * deg);
  // Six lumped muscles in antagonist pairs; F_max sums the Holzbaur et al. (2005) values of the
  // muscles in each lump; moment arms are representative constant values (docs/simulation.md).
  p.muscles = {{{"pectoralis", 1270.3, 0.14},
                {"infraspinatus", 1825.0, 0.10},
                {"anterior_deltoid", 1385.1, 0.10},
                {"latissimus", 1485.3, 0.20},
                {"biceps", 2308.5, 0.11},
                {"triceps", 2047.1, 0.12}}};
  p.moment_arm.setZero();
  p.moment_arm(0, 0) = 0.030;
  p.moment_arm(0, 1) = -0.020;
  p.moment_arm(1, 2) = 0.035;
  p.moment_arm(1, 3) = -0.035;
  p.moment_arm(1, 4) = 0.010;
  p.moment_arm(2, 4) = 0.030;
  p.moment_arm(1, 5) = -0.010;
  p.moment_arm(2, 5) = -0.020;
  p.optimal_posture = vec3(-10.0 * deg, 45.0 * deg, 90.0 * deg);
  p.force_length_width = 0.45;
  p.activation_time = 0.010;
  p.deactivation_time = 0.040;
  p.activation_smoothing = 10.0;
  p.residual_limit = 10.0;
  return p;
}

arm_model::arm_model(arm_parameters p) : p_(std::move(p)) {}

vec3 arm_model::elbow(const vec3& q) const {
  double l1 = p_.upper_arm.length;
  double x = l1 * std::sin(q[1]);
  return {x * std::cos(q[0]), x * std::sin(q[0]), -l1 * std::cos(q[1])};
}

vec3 arm_model::wrist(const vec3& q) const {
  double l1 = p_.upper_arm.length, l2 = p_.forearm.length;
  double x = l1 * std::sin(q[1]) + l2 * std::sin(q[1] + q[2]);
  double z = -l1 * std::cos(q[1]) - l2 * std::cos(q[1] + q[2]);
  return {x * std::cos(q[0]), x * std::sin(q[0]), z};
}

mat3 arm_model::wrist_jacobian(const vec3& q) const {
  double l1 = p_.upper_arm.length, l2 = p_.forearm.length;
  double s2 = std::sin(q[1]), c2 = std::cos(q[1]);
  double s23 = std::sin(q[1] + q[2]), c23 = std::cos(q[1] + q[2]);
  double c1 = std::cos(q[0]), s1 = std::sin(q[0]);
  double x = l1 * s2 + l2 * s23;
  double x2 = l1 * c2 + l2 * c23, z2 = l1 * s2 + l2 * s23;
  double x3 = l2 * c23, z3 = l2 * s23;
  mat3 j;
  j << -x * s1, x2 * c1, x3 * c1,  //
      x * c1, x2 * s1, x3 * s1,    //
      0.0, z2, z3;
  return j;
}

bool arm_model::within_limits(const vec3& q, double tolerance) const {
  for (int j = 0; j < 3; ++j)
    if (!(q[j] >= p_.lower_limit[j] - tolerance && q[j] <= p_.upper_limit[j] + tolerance))
      return false;
  return true;
}

std::optional<vec3> arm_model::inverse_kinematics(const vec3& p, double margin) const {
  double l1 = p_.upper_arm.length, l2 = p_.forearm.length;
  if (!p.allFinite()) return std::nullopt;
  double rho = std::hypot(p.x(), p.y());
  double r2 = rho * rho + p.z() * p.z();
  double cos3 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (cos3 > 1.0 || cos3 < -1.0) return std::nullopt;
  double q3 = std::acos(cos3);
  double alpha = std::atan2(l2 * std::sin(q3), l1 + l2 * std::cos(q3));
  // Two branches: the arm's plane facing the target (x = rho) or turned away (x = -rho).
  for (int branch = 0; branch < 2; ++branch) {
    double q1 = std::atan2(p.y(), p.x());
    double x = rho;
    if (branch == 1) {
      q1 = q1 > 0 ? q1 - std::numbers::pi : q1 + std::numbers::pi;
      x = -rho;
    }
    double phi = std::atan2(x, -p.z());
    vec3 q(q1, phi - alpha, q3);
    if (within_limits(q, -margin)) return q;
  }
  return std::nullopt;
}

mat3 arm_model::mass_matrix(const vec3& q) const {
  double zero[3] = {0, 0, 0};
  auto b = rigid_body_terms<double>(p_, q.data(), zero);
  mat3 m;
  m << b.m11, 0, 0, 0, b.m22, b.m23, 0, b.m23, b.m33;
  return m;
}

vec3 arm_model::coriolis(const vec3& q, const vec3& qdot) const {
  auto b = rigid_body_terms<double>(p_, q.data(), qdot.data());
  return {b.c[0], b.c[1], b.c[2]};
}

vec3 arm_model::gravity_torque(const vec3& q) const {
  double zero[3] = {0, 0, 0};
  auto b = rigid_body_terms<double>(p_, q.data(), zero);
  return {b.g[0], b.g[1], b.g[2]};
}

double arm_model::kinetic_energy(const vec3& q, const vec3& qdot) const {
  return 0.5 * qdot.dot(mass_matrix(q) * qdot);
}

double arm_model::potential_energy(const vec3& q) const {
  const auto& u = p_.upper_arm;
  const auto& f = p_.forearm;
  return -p_.gravity * (u.mass * u.com * std::cos(q[1]) +
                        f.mass * (u.length * std::cos(q[1]) + f.com * std::cos(q[1] + q[2])));
}

activations arm_model::fibre_lengths(const vec3& q) const {
  activations l;
  for (int m = 0; m < n_muscles; ++m)
    l[m] = 1.0 - p_.moment_arm.col(m).dot(q - p_.optimal_posture) / p_.muscles[m].optimal_length;
  return l;
}

activations arm_model::force_length(const vec3& q) const {
  activations l = fibre_lengths(q);
  activations f;
  for (int m = 0; m < n_muscles; ++m)
    f[m] = force_length_factor(l[m] - 1.0, p_.force_length_width);
  return f;
}

vec3 arm_model::muscle_torque(const vec3& q, const activations& a) const {
  vec3 tau;
  muscle_torque_t<double>(p_, q.data(), a.data(), tau.data());
  return tau;
}

double arm_model::activation_rate(double u, double a) const {
  return activation_eval_at(p_, u, a).rate;
}

vec3 arm_model::acceleration(const state& x, const vec3& tau_res) const {
  vec3 q = joint_angles(x), qd = joint_velocities(x);
  activations a = muscle_activations(x);
  vec3 tau = muscle_torque(q, a) + tau_res;
  vec3 qdd;
  acceleration_t<double>(p_, q.data(), qd.data(), tau.data(), qdd.data());
  return qdd;
}

state arm_model::derivative(const state& x, const control& u) const {
  state f;
  f.segment<3>(0) = x.segment<3>(3);
  f.segment<3>(3) = acceleration(x, u.segment<3>(n_muscles));
  for (int m = 0; m < n_muscles; ++m) f[6 + m] = activation_rate(u[m], x[6 + m]);
  return f;
}

namespace {

// The continuous dynamics and, when asked, their Jacobians: d qdd/d(q, qdot) by forward-mode
// differentiation, d qdd/d(a, tau_res) from M^-1 (both enter linearly), activation terms by hand.
void evaluate(const arm_parameters& p, const state& x, const control& u, state& f,
              dynamics_jacobian* jac) {
  using d6 = detail::dual<6>;
  f.segment<3>(0) = x.segment<3>(3);
  const double* a = x.data() + 6;
  if (!jac) {
    double q[3] = {x[0], x[1], x[2]}, qd[3] = {x[3], x[4], x[5]}, tau[3], qdd[3];
    muscle_torque_t<double>(p, q, a, tau);
    for (int j = 0; j < 3; ++j) tau[j] += u[n_muscles + j];
    acceleration_t<double>(p, q, qd, tau, qdd);
    for (int j = 0; j < 3; ++j) f[3 + j] = qdd[j];
    for (int m = 0; m < n_muscles; ++m) f[6 + m] = activation_eval_at(p, u[m], a[m]).rate;
    return;
  }
  d6 q[3], qd[3], tau[3], qdd[3];
  for (int j = 0; j < 3; ++j) {
    q[j] = d6::variable(x[j], j);
    qd[j] = d6::variable(x[3 + j], 3 + j);
  }
  muscle_torque_t<d6>(p, q, a, tau);
  for (int j = 0; j < 3; ++j) tau[j] += u[n_muscles + j];
  acceleration_t<d6>(p, q, qd, tau, qdd);
  jac->fx.setZero();
  jac->fu.setZero();
  jac->fx.block<3, 3>(0, 3).setIdentity();
  for (int j = 0; j < 3; ++j) {
    f[3 + j] = qdd[j].v;
    jac->fx.block<1, 6>(3 + j, 0) = qdd[j].d.transpose();
  }
  // M^-1 from the block structure.
  double zero[3] = {0, 0, 0}, qv[3] = {x[0], x[1], x[2]};
  auto b = rigid_body_terms<double>(p, qv, zero);
  double det = b.m22 * b.m33 - b.m23 * b.m23;
  mat3 minv;
  minv << 1.0 / b.m11, 0, 0, 0, b.m33 / det, -b.m23 / det, 0, -b.m23 / det, b.m22 / det;
  jac->fu.block<3, 3>(3, n_muscles) = minv;
  // d tau / d a_m = R(:, m) F_max,m f_L,m(q).
  Eigen::Matrix<double, 3, n_muscles> dtau_da;
  for (int m = 0; m < n_muscles; ++m) {
    double shortening = p.moment_arm.col(m).dot(vec3(qv[0], qv[1], qv[2]) - p.optimal_posture);
    double stretch = -shortening / p.muscles[m].optimal_length;
    double fl = force_length_factor(stretch, p.force_length_width);
    dtau_da.col(m) = p.moment_arm.col(m) * (p.muscles[m].max_force * fl);
  }
  jac->fx.block<3, n_muscles>(3, 6) = minv * dtau_da;
  for (int m = 0; m < n_muscles; ++m) {
    auto e = activation_eval_at(p, u[m], a[m]);
    f[6 + m] = e.rate;
    jac->fx(6 + m, 6 + m) = -e.slope;
    jac->fu(6 + m, m) = e.slope;
  }
}

}  // namespace

dynamics_jacobian arm_model::derivative_jacobian(const state& x, const control& u) const {
  dynamics_jacobian j;
  state f;
  evaluate(p_, x, u, f, &j);
  return j;
}

Eigen::Matrix<double, 3, n_state> arm_model::acceleration_jacobian(const state& x) const {
  dynamics_jacobian j;
  state f;
  evaluate(p_, x, control::Zero(), f, &j);
  return j.fx.block<3, n_state>(3, 0);
}

state arm_model::step(const state& x, const control& u, double dt, state* rate) const {
  state k1, k2, k3, k4;
  evaluate(p_, x, u, k1, nullptr);
  if (rate) *rate = k1;
  evaluate(p_, x + 0.5 * dt * k1, u, k2, nullptr);
  evaluate(p_, x + 0.5 * dt * k2, u, k3, nullptr);
  evaluate(p_, x + dt * k3, u, k4, nullptr);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

state arm_model::step(const state& x, const control& u, double dt, state_matrix& Fx,
                      Eigen::Matrix<double, n_state, n_control>& Fu, state* rate,
                      dynamics_jacobian* first_stage) const {
  // Chain rule through the four stages: dk_i = A_i (dx + c_i dt dk_{i-1}) + B_i du.
  state k1, k2, k3, k4;
  dynamics_jacobian j1, j2, j3, j4;
  evaluate(p_, x, u, k1, &j1);
  evaluate(p_, x + 0.5 * dt * k1, u, k2, &j2);
  evaluate(p_, x + 0.5 * dt * k2, u, k3, &j3);
  evaluate(p_, x + dt * k3, u, k4, &j4);
  if (rate) *rate = k1;
  if (first_stage) *first_stage = j1;
  const state_matrix eye = state_matrix::Identity();
  state_matrix d1x = j1.fx;
  input_matrix d1u = j1.fu;
  state_matrix d2x = j2.fx * (eye + 0.5 * dt * d1x);
  input_matrix d2u = j2.fx * (0.5 * dt * d1u) + j2.fu;
  state_matrix d3x = j3.fx * (eye + 0.5 * dt * d2x);
  input_matrix d3u = j3.fx * (0.5 * dt * d2u) + j3.fu;
  state_matrix d4x = j4.fx * (eye + dt * d3x);
  input_matrix d4u = j4.fx * (dt * d3u) + j4.fu;
  Fx = eye + (dt / 6.0) * (d1x + 2.0 * d2x + 2.0 * d3x + d4x);
  Fu = (dt / 6.0) * (d1u + 2.0 * d2u + 2.0 * d3u + d4u);
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

arm_model::holding arm_model::holding_activations(const vec3& q, double residual_weight) const {
  // tau_res = g(q) - B a with B = R diag(F_max f_L(q)); minimise a'a + w |g - B a|^2.
  activations fl = force_length(q);
  Eigen::Matrix<double, 3, n_muscles> b;
  for (int m = 0; m < n_muscles; ++m) b.col(m) = p_.moment_arm.col(m) * (p_.muscles[m].max_force * fl[m]);
  vec3 g = gravity_torque(q);
  Eigen::Matrix<double, n_muscles, n_muscles> h =
      2.0 * (Eigen::Matrix<double, n_muscles, n_muscles>::Identity() + residual_weight * b.transpose() * b);
  activations lin = -2.0 * residual_weight * b.transpose() * g;
  auto r = solve_box_qp<n_muscles>(h, lin, activations::Zero(), activations::Ones(), activations::Zero());
  holding out;
  out.a = r.x;
  out.tau_res = g - b * r.x;
  return out;
}

state arm_model::rest_state(const vec3& q, double residual_weight) const {
  state x;
  x.segment<3>(0) = q;
  x.segment<3>(3).setZero();
  x.segment<n_muscles>(6) = holding_activations(q, residual_weight).a;
  return x;
}

}  // namespace maherp::sim
