// Reader of the reaching data sets written by `maherp simulate` (format "maherp.dataset", version 1,
// documented in docs/datasets.md): validates the manifest, array sizes and checksums.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "maherp/runtime/hash.hpp"
#include "maherp/runtime/result.hpp"

namespace maherp::runtime {

inline constexpr std::string_view dataset_format = "maherp.dataset";
inline constexpr int dataset_version = 1;

// The checksum as the manifest writes it: "fnv1a64:" and 16 lower-case hex digits.
std::string checksum_string(std::uint64_t hash);

// One array file named by the manifest.
struct dataset_array {
  std::string label;
  std::string name;   // q, qdot, wrist, target, activation, excitation, residual, solver, noise_amplitude
  int noise = 0;      // noise level (percent) for q and noise_amplitude, 0 otherwise
  std::string file;   // relative to the data-set directory
  std::string dtype;  // float64 or float32
  std::vector<std::size_t> shape;
  std::string checksum;
};

struct dataset_definition {
  std::string name;         // e.g. "D-0-10-30"
  std::vector<int> noise;   // the noise levels it pools, in order
};

// The manifest, validated: every field present with the right type and consistent sizes.
struct dataset_manifest {
  int version = 0;
  double dt = 0;
  std::size_t samples = 0;
  std::size_t per_label = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> joints;
  std::vector<std::string> labels;
  std::vector<int> noise_levels;
  std::vector<dataset_definition> datasets;
  // test[label index]: sorted trajectory indices of the test split (the same at every noise level).
  std::vector<std::vector<std::size_t>> test;
  std::vector<dataset_array> arrays;
  const dataset_array* find(std::string_view label, std::string_view name, int noise = 0) const;
};

// The trajectories of one label in one data set. Pooled sets hold each noise level's copy of the
// label's trajectories one after the other: trajectory m * per_label + k is trajectory k at the
// m-th pooled level.
struct dataset_label {
  std::string name;
  std::size_t count = 0;
  std::vector<double> q;       // count x samples x 3, radians (noisy in a noisy set)
  std::vector<double> wrist;   // count x samples x 3, metres, noise-free
  std::vector<double> target;  // count x 3, metres
  std::vector<int> noise;      // per trajectory, percent
  std::vector<std::size_t> source;  // per trajectory, its index k within the label
  std::vector<bool> test;      // per trajectory: in the test split
  double angle(std::size_t traj, std::size_t t, std::size_t joint, std::size_t samples) const {
    return q[(traj * samples + t) * 3 + joint];
  }
};

struct dataset {
  std::string name;
  double dt = 0;
  std::size_t samples = 0;
  std::vector<std::string> joints;
  std::vector<dataset_label> labels;
  const dataset_label* find(std::string_view label) const;
};

// The readers return a result (result.hpp), never an exception for bad input; each problem names
// the file it is about ("'DIR/manifest.json': /labels/0: ..."), and error() gives them one per
// line.

// Reads and validates DIR/manifest.json (not the arrays).
result<dataset_manifest> read_dataset_manifest(const std::filesystem::path& dir);
// Loads one data set ("D-0", "D-10", "D-0-10-30", ...) with every array size and checksum checked.
result<dataset> load_dataset(const std::filesystem::path& dir, std::string_view name);
// Checks every array named by the manifest (sizes, checksums, finite values).
std::optional<std::string> verify_dataset(const std::filesystem::path& dir);

}  // namespace maherp::runtime
