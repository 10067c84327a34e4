// Deterministic generation of the reach data sets: fixed warm-start chains solved by a pool of
// std::threads, each chain writing only its own slots.
#include "maherp/sim/generator.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <numbers>
#include <thread>

#include <fmt/format.h>

namespace maherp::sim {

vec3 target_volume::point(int ix, int iy, int iz) const {
  const double h = side / grid;
  auto offset = [&](int i) { return (i + 0.5) * h - 0.5 * side; };
  return centre + vec3(offset(ix), offset(iy), offset(iz));
}

std::vector<vec3> target_volume::serpentine() const {
  std::vector<vec3> out;
  out.reserve(static_cast<std::size_t>(grid) * grid * grid);
  int layer = 0;
  for (int iz = 0; iz < grid; ++iz, ++layer) {
    for (int r = 0; r < grid; ++r) {
      // Rows run back and forth in y, layers back and forth in x and y, so that consecutive
      // points are grid neighbours.
      int iy = (layer % 2 == 0) ? r : grid - 1 - r;
      for (int c = 0; c < grid; ++c) {
        int ix = ((r + layer * grid) % 2 == 0) ? c : grid - 1 - c;
        out.push_back(point(ix, iy, iz));
      }
    }
  }
  return out;
}

std::string reach_label::name() const { return fmt::format("{}_to_{}", from, to); }

const std::vector<std::string>& standard_labels() {
  static const std::vector<std::string> labels = {"I_to_A", "I_to_B", "I_to_C", "A_to_B", "A_to_C",
                                                  "B_to_A", "B_to_C", "C_to_A", "C_to_B"};
  return labels;
}

std::optional<reach_label> parse_label(std::string_view name) {
  if (name.size() != 6 || name.substr(1, 4) != "_to_") return std::nullopt;
  char from = name[0], to = name[5];
  auto target = [](char c) { return c == 'A' || c == 'B' || c == 'C'; };
  if (!(from == 'I' || target(from)) || !target(to) || from == to) return std::nullopt;
  return reach_label{from, to};
}

vec3 generation_options::default_initial_posture() {
  constexpr double deg = std::numbers::pi / 180.0;
  return {15.0 * deg, 10.0 * deg, 85.0 * deg};
}

std::array<target_volume, 3> generation_options::default_volumes() {
  return {{{"A", vec3(0.20, -0.30, 0.15), 0.05, 10},
           {"B", vec3(0.40, -0.10, 0.20), 0.05, 10},
           {"C", vec3(0.15, 0.05, 0.10), 0.05, 10}}};
}

std::vector<vec3> trajectory_targets(const target_volume& v, int count) {
  std::vector<vec3> all = v.serpentine();
  if (count <= 0) return {};
  if (static_cast<std::size_t>(count) >= all.size()) {
    all.resize(std::min(all.size(), static_cast<std::size_t>(count)));
    return all;
  }
  std::vector<vec3> out;
  out.reserve(count);
  for (int k = 0; k < count; ++k)
    out.push_back(all[static_cast<std::size_t>(k) * all.size() / static_cast<std::size_t>(count)]);
  return out;
}

std::vector<vec3> uniform_targets(const target_volume& v, int count, std::uint64_t seed) {
  std::vector<vec3> cells = trajectory_targets(v, count);
  const double h = v.side / v.grid;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    // SplitMix64 keyed by (seed, volume, index): the same targets whatever the thread count.
    std::uint64_t mix = seed * 0x9e3779b97f4a7c15ULL ^ (std::uint64_t(k) << 8) ^
                        std::uint64_t(static_cast<unsigned char>(v.name.empty() ? 0 : v.name[0]));
    auto uniform = [&mix]() {
      std::uint64_t z = (mix += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      z ^= z >> 31;
      return static_cast<double>(z >> 11) * 0x1.0p-53;
    };
    for (int j = 0; j < 3; ++j) cells[k][j] += (uniform() - 0.5) * h;
  }
  return cells;
}

std::vector<vec3> targets_of(const generation_options& o, const target_volume& v, int count) {
  return o.targets == target_placement::uniform ? uniform_targets(v, count, o.target_seed)
                                                : trajectory_targets(v, count);
}

namespace {

const target_volume& volume_of(const generation_options& o, char name) {
  for (const auto& v : o.volumes)
    if (v.name.size() == 1 && v.name[0] == name) return v;
  return o.volumes[0];
}

bool acceptable(const reach_solution& s, double tolerance) {
  return s.converged && std::isfinite(s.cost) && s.final_error <= tolerance && s.limit_excess <= 0.0;
}

std::string why_not(const reach_solution& s, double tolerance) {
  if (!s.converged) return s.status;
  if (s.limit_excess > 0.0) return fmt::format("leaves the joint limits by {:.4f} rad", s.limit_excess);
  return fmt::format("ends {:.2f} mm from the target (tolerance {:.2f} mm)", s.final_error * 1e3,
                     tolerance * 1e3);
}

}  // namespace

reach_record solve_with_retries(const arm_model& arm, const reach_problem& problem,
                                const reach_solution* warm, const reach_solution* reference,
                                double tolerance, reach_solution* kept) {
  reach_record r;
  r.target = problem.target;
  struct attempt {
    const reach_solution* start;
    int max_iterations;
    double position_scale;
  };
  std::vector<attempt> plan;
  if (warm) plan.push_back({warm, 100, 1.0});
  if (reference && reference != warm) plan.push_back({reference, 300, 1.0});
  plan.push_back({nullptr, 500, 1.0});
  plan.push_back({nullptr, 500, 10.0});
  std::string last_reason;
  for (const attempt& a : plan) {
    reach_problem pb = problem;
    pb.weights.position *= a.position_scale;
    solver_options opt;
    opt.max_iterations = a.max_iterations;
    reach_solution s = solve_reach(arm, pb, opt, a.start);
    ++r.attempts;
    r.iterations += s.iterations;
    if (acceptable(s, tolerance)) {
      r.ok = true;
      r.status = s.status;
      r.x = s.x;
      r.u = s.u;
      r.cost = s.cost;
      r.final_error = s.final_error;
      r.final_speed = s.final_speed;
      if (kept) *kept = std::move(s);
      return r;
    }
    last_reason = why_not(s, tolerance);
    if (!kept || a.start == nullptr) {
      // Keep the best failed attempt's numbers for the report.
      r.final_error = s.final_error;
      r.final_speed = s.final_speed;
      r.cost = s.cost;
    }
  }
  r.ok = false;
  r.status = fmt::format("failed after {} attempts: {}", r.attempts, last_reason);
  return r;
}

std::optional<sim_error> validate(const arm_model& arm, const generation_options& o) {
  auto bad = [](std::string message) {
    return sim_error{sim_error_kind::bad_options, std::move(message)};
  };
  if (o.labels.empty()) return bad("no labels to simulate");
  std::vector<std::string> seen;
  for (const auto& l : o.labels) {
    if (!parse_label(l)) {
      std::string known;
      for (const auto& s : standard_labels()) known += (known.empty() ? "" : ", ") + s;
      return bad(fmt::format("unknown label '{}' (known labels: {})", l, known));
    }
    if (std::find(seen.begin(), seen.end(), l) != seen.end())
      return bad(fmt::format("label '{}' is given twice", l));
    seen.push_back(l);
  }
  for (const auto& v : o.volumes) {
    if (!(v.side > 0) || v.grid <= 0) return bad(fmt::format("volume {} is empty", v.name));
    int capacity = v.grid * v.grid * v.grid;
    if (o.per_label <= 0)
      return bad(fmt::format("the number of trajectories per label must be positive (got {})",
                             o.per_label));
    if (o.per_label > capacity)
      return bad(fmt::format("at most {} trajectories per label: volume {} has {} grid points",
                             capacity, v.name, capacity));
  }
  if (o.threads <= 0)
    return bad(fmt::format("the number of threads must be positive (got {})", o.threads));
  if (!arm.within_limits(o.initial_posture))
    return bad("the initial posture is outside the joint limits");
  // Every target of every volume the labels use must be reachable inside the joint limits, with
  // the solver's soft-limit margin to spare.
  for (const auto& v : o.volumes) {
    bool used = false;
    for (const auto& l : o.labels) {
      auto lab = parse_label(l);
      if (lab->to == v.name[0] || lab->from == v.name[0]) used = true;
    }
    if (!used) continue;
    for (const vec3& p : targets_of(o, v, o.per_label)) {
      if (!arm.inverse_kinematics(p, o.weights.limit_margin)) {
        return sim_error{
            sim_error_kind::unreachable,
            fmt::format("target ({:.4f}, {:.4f}, {:.4f}) m of volume {} is unreachable: no posture "
                        "inside the "
                        "joint limits puts the wrist there (reach {:.2f} m)",
                        p.x(), p.y(), p.z(), v.name,
                        arm.parameters().upper_arm.length + arm.parameters().forearm.length)};
      }
    }
  }
  return std::nullopt;
}

label_reach_result solve_label_reach(const arm_model& arm, const generation_options& o,
                                     std::string_view label_name) {
  label_reach_result r;
  auto fail = [&r](sim_error_kind kind, std::string message) {
    r.error = sim_error{kind, std::move(message)};
    return r;
  };
  auto label = parse_label(label_name);
  if (!label)
    return fail(sim_error_kind::bad_options, fmt::format("unknown label '{}'", label_name));
  auto centre = [&](char v) {
    for (const auto& vol : o.volumes)
      if (vol.name[0] == v) return vol.centre;
    return vec3(0, 0, 0);
  };
  reach_problem pb;
  pb.weights = o.weights;
  pb.x0 = arm.rest_state(o.initial_posture, o.weights.residual);
  reach_solution s;
  if (label->from != 'I') {
    // The chain: the reach into the start volume first; this reach starts where it ends.
    pb.target = centre(label->from);
    if (!arm.inverse_kinematics(pb.target, o.weights.limit_margin)) {
      return fail(sim_error_kind::unreachable,
                  fmt::format("the centre of volume {} is unreachable", label->from));
    }
    auto first = solve_with_retries(arm, pb, nullptr, nullptr, o.tolerance, &s);
    if (!first.ok) {
      return fail(sim_error_kind::solver_failed,
                  fmt::format("the reach I_to_{} failed: {}", label->from, first.status));
    }
    pb.x0 = s.x.back();
  }
  pb.target = centre(label->to);
  if (!arm.inverse_kinematics(pb.target, o.weights.limit_margin)) {
    return fail(sim_error_kind::unreachable, "the preview target is unreachable");
  }
  auto reach = solve_with_retries(arm, pb, nullptr, nullptr, o.tolerance, &s);
  if (!reach.ok) {
    return fail(sim_error_kind::solver_failed,
                fmt::format("the reach {} failed: {}", label_name, reach.status));
  }
  r.value = label_reach{std::move(s), pb.target};
  return r;
}

generation_result generate(const arm_model& arm, const generation_options& o) {
  auto t0 = std::chrono::steady_clock::now();
  generation_result result;
  const int n = o.per_label;
  const int chunk = std::max(1, o.chunk);
  const state x_initial = arm.rest_state(o.initial_posture, o.weights.residual);

  // Labels to solve: the requested ones and the reaches from I they start from.
  std::vector<reach_label> stage1, stage2;
  auto add_unique = [](std::vector<reach_label>& v, reach_label l) {
    for (auto& e : v)
      if (e.from == l.from && e.to == l.to) return;
    v.push_back(l);
  };
  for (const auto& name : o.labels) {
    reach_label l = *parse_label(name);
    if (l.from == 'I') {
      add_unique(stage1, l);
    } else {
      add_unique(stage1, reach_label{'I', l.from});
      add_unique(stage2, l);
    }
  }
  std::map<std::string, std::vector<reach_record>> solved;
  std::map<std::string, reach_solution> reference;
  std::atomic<std::size_t> done{0};
  const std::size_t total = (stage1.size() + stage2.size()) * static_cast<std::size_t>(n);

  auto run_stage = [&](const std::vector<reach_label>& labels) {
    // References: one reach per label to its volume's centre, cold-started, solved up front so
    // that every chain starts from the same solution whatever the thread count.
    std::vector<reach_solution> refs(labels.size());
    std::vector<std::vector<reach_record>*> slots;
    for (std::size_t i = 0; i < labels.size(); ++i) {
      auto& v = solved[labels[i].name()];
      v.assign(n, reach_record{});
      slots.push_back(&v);
    }
    struct task {
      std::size_t label;
      int begin, end;
    };
    std::vector<task> tasks;
    for (std::size_t i = 0; i < labels.size(); ++i)
      for (int b = 0; b < n; b += chunk) tasks.push_back({i, b, std::min(n, b + chunk)});
    std::atomic<std::size_t> next_ref{0}, next_task{0};
    // The start of reach k: I, or the final state of reach k from I into the start volume
    // (k < 0: of that label's reference). Empty when that reach failed.
    auto start_state = [&](const reach_label& l, int k) -> std::optional<state> {
      if (l.from == 'I') return x_initial;
      const std::string prior = reach_label{'I', l.from}.name();
      const auto& x = k < 0 ? reference.at(prior).x : solved.at(prior)[k].x;
      if (x.empty()) return std::nullopt;
      return x.back();
    };
    auto worker = [&]() {
      for (std::size_t i; (i = next_ref.fetch_add(1)) < labels.size();) {
        reach_problem pb;
        auto x0 = start_state(labels[i], -1);
        if (!x0) continue;
        pb.x0 = *x0;
        pb.target = volume_of(o, labels[i].to).centre;
        pb.weights = o.weights;
        reach_solution s;
        solve_with_retries(arm, pb, nullptr, nullptr, o.tolerance, &s);
        refs[i] = std::move(s);
      }
    };
    auto chain_worker = [&]() {
      for (std::size_t t; (t = next_task.fetch_add(1)) < tasks.size();) {
        const task& tk = tasks[t];
        const reach_label& l = labels[tk.label];
        std::vector<vec3> targets = targets_of(o, volume_of(o, l.to), n);
        const reach_solution* ref = &refs[tk.label];
        const bool ref_ok = !ref->x.empty() && ref->converged;
        reach_solution prev;
        bool have_prev = false;
        for (int k = tk.begin; k < tk.end; ++k) {
          auto x0 = start_state(l, k);
          if (!x0) {
            reach_record r;
            r.index = k;
            r.target = targets[k];
            r.status = fmt::format("its start, reach #{} of I_to_{}, failed", k, l.from);
            (*slots[tk.label])[k] = std::move(r);
            done.fetch_add(1);
            continue;
          }
          reach_problem pb;
          pb.x0 = *x0;
          pb.target = targets[k];
          pb.weights = o.weights;
          const reach_solution* warm = have_prev ? &prev : (ref_ok ? ref : nullptr);
          reach_solution kept;
          reach_record r = solve_with_retries(arm, pb, warm, ref_ok ? ref : nullptr, o.tolerance, &kept);
          r.index = k;
          if (r.ok) {
            prev = std::move(kept);
            have_prev = true;
          }
          (*slots[tk.label])[k] = std::move(r);
          done.fetch_add(1);
        }
      }
    };
    auto run_pool = [&](auto fn) {
      std::vector<std::thread> pool;
      std::atomic<bool> finished{false};
      for (int i = 0; i < o.threads; ++i) pool.emplace_back(fn);
      std::thread joiner([&] {
        for (auto& th : pool) th.join();
        finished = true;
      });
      while (!finished) {
        if (o.progress) o.progress(done.load(), total);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      joiner.join();
    };
    run_pool(worker);
    for (std::size_t i = 0; i < labels.size(); ++i) reference[labels[i].name()] = refs[i];
    run_pool(chain_worker);
  };
  run_stage(stage1);
  run_stage(stage2);
  if (o.progress) o.progress(done.load(), total);

  for (auto& [name, records] : solved) {
    for (const auto& r : records) {
      ++result.solved;
      if (r.attempts > 1) ++result.retried;
      if (!r.ok) {
        ++result.failed;
        result.failures.push_back(fmt::format("{} #{} (target {:.4f}, {:.4f}, {:.4f}): {}", name, r.index,
                                              r.target.x(), r.target.y(), r.target.z(), r.status));
      } else if (r.final_error >= result.worst_error) {
        result.worst_error = r.final_error;
        result.worst = fmt::format("{} #{}", name, r.index);
      }
    }
  }
  for (const auto& name : o.labels) result.labels.push_back({name, solved[name]});
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace maherp::sim
