// The reaching data sets of the paper: initial pose I, target volumes A, B, C, nine labels, and the
// deterministic, multi-threaded generation of their optimal reaches.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "maherp/sim/arm.hpp"
#include "maherp/sim/reach.hpp"

namespace maherp::sim {

// A cube of side `side` centred at `centre`, sampled on a grid x grid x grid lattice.
struct target_volume {
  std::string name;
  vec3 centre = vec3::Zero();
  double side = 0.05;
  int grid = 10;
  // Point (ix, iy, iz): centre + (i + 1/2) side / grid - side / 2 per axis.
  vec3 point(int ix, int iy, int iz) const;
  // All grid points in serpentine (boustrophedon) order, consecutive points 5 mm apart.
  std::vector<vec3> serpentine() const;
};

// A reach label "X_to_Y": from the initial pose I or the final pose of a reach into X, to Y.
struct reach_label {
  char from = 'I';
  char to = 'A';
  std::string name() const;
};

// The nine labels of the paper, in the documented order.
const std::vector<std::string>& standard_labels();
std::optional<reach_label> parse_label(std::string_view name);

// Where the targets of a volume lie: on its grid (the paper's data), or uniformly inside the cube,
// off the grid (one uniform point inside each grid cell the grid order would use, seeded).
enum class target_placement { grid, uniform };

struct generation_options {
  std::vector<std::string> labels = standard_labels();
  target_placement targets = target_placement::grid;
  std::uint64_t target_seed = 1;  // for target_placement::uniform
  int per_label = 1000;
  int threads = 1;
  vec3 initial_posture = default_initial_posture();
  std::array<target_volume, 3> volumes = default_volumes();
  reach_weights weights;
  double tolerance = 0.002;  // m: a kept reach ends this close to its target, or is a failure
  int chunk = 100;           // reaches per warm-start chain; fixed, so results ignore `threads`
  // Called from the calling thread about ten times a second: (reaches done, reaches in total).
  std::function<void(std::size_t, std::size_t)> progress;

  static vec3 default_initial_posture();
  static std::array<target_volume, 3> default_volumes();
};

struct reach_record {
  int index = 0;           // trajectory index within the label
  vec3 target = vec3::Zero();
  std::vector<state> x;    // 251 states
  std::vector<control> u;  // 250 controls
  double cost = 0;
  double final_error = 0;  // m
  double final_speed = 0;  // m/s
  int iterations = 0;      // over all attempts
  int attempts = 0;
  bool ok = false;
  std::string status;
};

struct label_result {
  std::string label;
  std::vector<reach_record> reaches;
};

struct generation_result {
  std::vector<label_result> labels;  // the requested labels, in request order
  std::size_t solved = 0;            // reaches solved, prerequisites included
  std::size_t failed = 0;
  std::size_t retried = 0;           // reaches that needed more than one attempt
  double worst_error = 0;            // m, over the kept reaches
  std::string worst;                 // "label #k" of the worst error
  std::vector<std::string> failures;  // "label #k: why"
  double seconds = 0;
};

// Why the simulator refused options or could not solve a reach. The kind decides what the caller
// does (the CLI's exit status): bad options are a usage error; an unreachable target or a failed
// solve is a problem of the model's input.
enum class sim_error_kind {
  bad_options,    // unknown or repeated label, counts out of range, an empty volume
  unreachable,    // a target that no posture inside the joint limits puts the wrist on
  solver_failed,  // a reach that did not end within the tolerance of its target
};

struct sim_error {
  sim_error_kind kind = sim_error_kind::bad_options;
  std::string message;  // one sentence for the user
};

// Checks options before any work: labels known, counts positive and within the grid, every target
// reachable inside the joint limits. Returns the first problem, or nothing.
std::optional<sim_error> validate(const arm_model& arm, const generation_options& options);

// One reach of a label to the centre of its target volume (the preview picture). A label that does
// not start at I starts where the reach from I to the centre of its start volume ends, so that
// reach is solved first.
struct label_reach {
  reach_solution solution;
  vec3 target = vec3::Zero();
};
struct label_reach_result {
  std::optional<label_reach> value;
  std::optional<sim_error> error;  // set exactly when value is not
};
label_reach_result solve_label_reach(const arm_model& arm, const generation_options& options,
                                     std::string_view label);

// The trajectory targets of one volume for `count` trajectories: the serpentine order, subsampled
// evenly when count is smaller than the grid.
std::vector<vec3> trajectory_targets(const target_volume& v, int count);
// The same cells in the same order, each target moved to a uniform point inside its cell (of
// side side / grid), drawn from a generator keyed by (seed, volume name, index): uniform inside the
// cube when every cell is used; `count` from the evenly spread cells otherwise.
std::vector<vec3> uniform_targets(const target_volume& v, int count, std::uint64_t seed);
// trajectory_targets or uniform_targets, as the options say.
std::vector<vec3> targets_of(const generation_options& o, const target_volume& v, int count);

// Solves every reach the requested labels need. Deterministic: the same options give the same
// numbers whatever `threads` is.
generation_result generate(const arm_model& arm, const generation_options& options);

// Solves one reach with the retry policy of the generator (warm start, then the label's reference,
// then a cold start with a stiffer terminal weight).
reach_record solve_with_retries(const arm_model& arm, const reach_problem& problem,
                                const reach_solution* warm, const reach_solution* reference,
                                double tolerance, reach_solution* kept);

}  // namespace maherp::sim
