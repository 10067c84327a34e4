// Optimal reaches: a small batch of every label converges, ends on target at rest, respects the
// joint limits and the excitation box, and has a single-peaked wrist speed profile.
#include <gtest/gtest.h>

#include <numbers>

#include "maherp/sim/generator.hpp"
#include "maherp/sim/reach.hpp"

namespace maherp::sim {
namespace {

// Rises to its peak and falls after it, allowing wiggles of 2% of the peak.
bool single_peaked(const std::vector<double>& s) {
  std::size_t peak = 0;
  for (std::size_t i = 1; i < s.size(); ++i)
    if (s[i] > s[peak]) peak = i;
  const double tol = 0.02 * s[peak];
  double run = 0;
  for (std::size_t i = 1; i <= peak; ++i) {
    run = std::max(run, s[i - 1]);
    if (s[i] < run - tol) return false;
  }
  run = s[peak];
  for (std::size_t i = peak + 1; i < s.size(); ++i) {
    if (s[i] > run + tol) return false;
    run = std::min(run, s[i]);
  }
  return true;
}

TEST(Reach, SmallBatchOfEveryLabel) {
  arm_model arm;
  generation_options o;
  o.per_label = 3;
  o.threads = 2;
  ASSERT_FALSE(validate(arm, o));
  generation_result r = generate(arm, o);
  EXPECT_EQ(r.failed, 0u);
  for (const auto& f : r.failures) ADD_FAILURE() << f;
  ASSERT_EQ(r.labels.size(), 9u);
  std::map<std::string, const label_result*> by_name;
  for (const auto& l : r.labels) by_name[l.label] = &l;
  const auto& p = arm.parameters();
  for (const auto& l : r.labels) {
    auto lab = *parse_label(l.label);
    ASSERT_EQ(l.reaches.size(), 3u);
    for (const auto& rec : l.reaches) {
      SCOPED_TRACE(l.label + " #" + std::to_string(rec.index));
      ASSERT_TRUE(rec.ok) << rec.status;
      ASSERT_EQ(rec.x.size(), 251u);
      ASSERT_EQ(rec.u.size(), 250u);
      const state& end = rec.x.back();
      EXPECT_LE((arm.wrist(joint_angles(end)) - rec.target).norm(), 0.002);
      EXPECT_LT(joint_velocities(end).norm(), 0.02);  // rad/s
      EXPECT_LT(rec.final_speed, 0.005);              // m/s
      for (const state& x : rec.x) {
        EXPECT_TRUE(arm.within_limits(joint_angles(x)));
        EXPECT_TRUE((muscle_activations(x).array() >= -1e-12).all() && (muscle_activations(x).array() <= 1).all());
      }
      for (const control& u : rec.u) {
        EXPECT_TRUE((u.head<n_muscles>().array() >= 0).all() && (u.head<n_muscles>().array() <= 1).all());
        EXPECT_LE(u.tail<n_residuals>().cwiseAbs().maxCoeff(), p.residual_limit);
      }
      std::vector<double> speed;
      for (std::size_t k = 0; k + 1 < rec.x.size(); ++k)
        speed.push_back((arm.wrist(joint_angles(rec.x[k + 1])) - arm.wrist(joint_angles(rec.x[k]))).norm() / 0.004);
      EXPECT_TRUE(single_peaked(speed));
      // Chaining: reach k of X_to_Y starts where reach k of I_to_X ended; I_to_X starts at rest at I.
      if (lab.from == 'I') {
        EXPECT_LT((joint_angles(rec.x[0]) - o.initial_posture).norm(), 1e-15);
        EXPECT_EQ(joint_velocities(rec.x[0]).norm(), 0.0);
      }
    }
  }
  // The A_to_B reaches start at the end of the I_to_A reaches (generated as prerequisites here).
  const auto& ab = by_name.at("A_to_B")->reaches;
  const auto& ia = by_name.at("I_to_A")->reaches;
  for (std::size_t k = 0; k < ab.size(); ++k) EXPECT_EQ(ab[k].x.front(), ia[k].x.back());
  EXPECT_LE(r.worst_error, 0.002);
}

TEST(Reach, ReportsNonConvergenceInsteadOfHidingIt) {
  arm_model arm;
  reach_problem pb;
  pb.x0 = arm.rest_state(generation_options::default_initial_posture(), 1.0);
  pb.target = vec3(0.40, -0.10, 0.20);
  solver_options opt;
  opt.max_iterations = 2;
  reach_solution s = solve_reach(arm, pb, opt);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.status, "iteration limit reached");
  EXPECT_GT(s.final_error, 0.002);
  // The generator's retry policy then solves it, or reports it failed: never a silent miss.
  reach_solution kept;
  reach_record r = solve_with_retries(arm, pb, nullptr, nullptr, 0.002, &kept);
  ASSERT_TRUE(r.ok) << r.status;
  EXPECT_LE(kept.final_error, 0.002);
}

// The reach's cost J(u) = total(rollout(u), u), the dynamics stepped by RK4 as the solver does.
double reach_cost_of(const arm_model& arm, const reach_problem& pb, const std::vector<control>& u) {
  std::vector<state> x{pb.x0};
  for (const control& uk : u) x.push_back(arm.step(x.back(), uk, pb.dt));
  return reach_cost(arm, pb).total(x, u);
}

// iLQR on the arm: the cost never increases from one iteration to the next (a step is only
// accepted when it lowers the cost), and at the solution the cost's gradient, by central finite
// differences through the rollout, is near zero for every control away from its bounds (a
// control at a bound may have a gradient pointing out of the box).
TEST(Reach, CostDecreasesAndGradientVanishesOnFreeControls) {
  arm_model arm;
  reach_problem pb;
  pb.x0 = arm.rest_state(generation_options::default_initial_posture(), 1.0);
  pb.target = arm.wrist(generation_options::default_initial_posture()) + vec3(0.03, 0.02, -0.02);
  pb.steps = 60;
  pb.dt = 0.005;
  solver_options opt;
  std::vector<double> costs;
  opt.trace = [&](int, double cost, double, double) { costs.push_back(cost); };
  const reach_solution s = solve_reach(arm, pb, opt);
  ASSERT_TRUE(s.converged) << s.status;
  ASSERT_GE(costs.size(), 2u);
  for (std::size_t k = 1; k < costs.size(); ++k) EXPECT_LE(costs[k], costs[k - 1]) << "iteration " << k;
  EXPECT_NEAR(reach_cost_of(arm, pb, s.u), s.cost, 1e-9 * s.cost);
  EXPECT_LT(s.cost, costs.front());

  // At the solution every control away from its bounds has a small gradient. Measured: 0.027 at
  // most (on the last controls, while the solver's steps have become tiny; the cost is 0.027 and
  // an excitation's own effort gradient is 2 dt w_e u, about 1e-3); the bound is 0.1, and an
  // effort gradient wrong by a factor of 2 in the backward pass leaves 0.6.
  const control lo = control_lower(arm), hi = control_upper(arm);
  auto gradient = [&](const std::vector<control>& u, int k, int m) {
    const double h = 1e-6;
    auto up = u, down = u;
    up[static_cast<std::size_t>(k)][m] += h;
    down[static_cast<std::size_t>(k)][m] -= h;
    return (reach_cost_of(arm, pb, up) - reach_cost_of(arm, pb, down)) / (2 * h);
  };
  double worst = 0;
  int free = 0;
  for (int k = 0; k < pb.steps; k += 3)
    for (int m = 0; m < n_control; ++m) {
      const double v = s.u[static_cast<std::size_t>(k)][m];
      if (v - lo[m] < 1e-3 || hi[m] - v < 1e-3) continue;
      worst = std::max(worst, std::abs(gradient(s.u, k, m)));
      ++free;
    }
  EXPECT_GT(free, 20);
  EXPECT_LT(worst, 0.1) << "largest gradient on a free control";
  RecordProperty("largest_free_gradient", std::to_string(worst));
}

TEST(Reach, ValidateRejectsBadOptions) {
  arm_model arm;
  generation_options o;
  o.labels = {"I_to_A", "X_to_B"};
  ASSERT_TRUE(validate(arm, o));
  EXPECT_EQ(validate(arm, o)->kind, sim_error_kind::bad_options);
  EXPECT_NE(validate(arm, o)->message.find("unknown label 'X_to_B'"), std::string::npos);
  o = {};
  o.per_label = 0;
  EXPECT_EQ(validate(arm, o)->kind, sim_error_kind::bad_options);
  EXPECT_NE(validate(arm, o)->message.find("must be positive"), std::string::npos);
  o = {};
  o.volumes[1].centre = vec3(0.7, 0, 0);
  // 0.7 m from the shoulder is beyond the arm's reach (upper arm + forearm): a typed error.
  EXPECT_EQ(validate(arm, o)->kind, sim_error_kind::unreachable);
  EXPECT_NE(validate(arm, o)->message.find("unreachable"), std::string::npos);
  o = {};
  o.labels = {"I_to_A", "I_to_A"};
  EXPECT_EQ(validate(arm, o)->kind, sim_error_kind::bad_options);
  EXPECT_NE(validate(arm, o)->message.find("twice"), std::string::npos);
  EXPECT_FALSE(validate(arm, generation_options{}));
}

TEST(Reach, LabelReachChainsFromTheStartVolumeAndTypesItsErrors) {
  arm_model arm;
  generation_options o;
  auto bad = solve_label_reach(arm, o, "I_to_Q");
  ASSERT_FALSE(bad.value);
  EXPECT_EQ(bad.error->kind, sim_error_kind::bad_options);
  o.volumes[0].centre = vec3(0.9, 0, 0);  // A out of reach: the chain into A cannot start
  auto far = solve_label_reach(arm, o, "A_to_B");
  ASSERT_FALSE(far.value);
  EXPECT_EQ(far.error->kind, sim_error_kind::unreachable);
  o = {};
  auto chained = solve_label_reach(arm, o, "C_to_A");
  ASSERT_TRUE(chained.value) << chained.error->message;
  EXPECT_FALSE(chained.error);
  // It ends at the centre of A and starts where a reach into C ends: at C's centre, within the
  // tolerance, not at the initial posture.
  const auto& x = chained.value->solution.x;
  EXPECT_LE((arm.wrist(joint_angles(x.back())) - o.volumes[0].centre).norm(), o.tolerance);
  EXPECT_LE((arm.wrist(joint_angles(x.front())) - o.volumes[2].centre).norm(), o.tolerance);
  EXPECT_EQ(chained.value->target, o.volumes[0].centre);
}

TEST(Reach, TargetsOfASubsetSpreadOverTheCube) {
  target_volume v{"B", vec3(0.40, -0.10, 0.20), 0.05, 10};
  auto all = trajectory_targets(v, 1000);
  EXPECT_EQ(all, v.serpentine());
  auto few = trajectory_targets(v, 10);
  ASSERT_EQ(few.size(), 10u);
  EXPECT_EQ(few[0], all[0]);
  EXPECT_EQ(few[5], all[500]);
}

}  // namespace
}  // namespace maherp::sim
