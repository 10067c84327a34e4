// The "maherp.dataset" writer: byte-for-byte reproducible for the same options and seed.
#include "maherp/sim/dataset_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include <sys/stat.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "maherp/runtime/dataset.hpp"
#include "maherp/version.hpp"
#include "maherp/runtime/sampler.hpp"

namespace maherp::sim {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

std::uint64_t stream_key(std::uint64_t seed, std::string_view purpose, std::string_view label,
                         std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = runtime::fnv1a64(purpose);
  h = runtime::fnv1a64(label, h);
  std::string tail = fmt::format(":{}:{}:{}", seed, a, b);
  return runtime::fnv1a64(tail, h);
}

struct array_writer {
  fs::path root;
  json entries = json::array();
  std::string error;

  template <class T>
  void write(const std::string& label, const std::string& name, int noise, const std::string& file,
             const std::vector<T>& data, std::vector<std::size_t> shape) {
    if (!error.empty()) return;
    static_assert(std::endian::native == std::endian::little, "the format is little-endian");
    std::string bytes(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(T));
    fs::path p = root / file;
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      error = fmt::format("cannot write '{}'", p.string());
      return;
    }
    entries.push_back({{"label", label},
                       {"name", name},
                       {"noise", noise},
                       {"file", file},
                       {"dtype", sizeof(T) == 8 ? "float64" : "float32"},
                       {"shape", shape},
                       {"checksum", runtime::checksum_string(runtime::fnv1a64(bytes))}});
  }
};

std::string shortest(double v) { return fmt::format("{}", v); }

json model_json(const arm_model& arm, const generation_options& gen) {
  const auto& p = arm.parameters();
  auto seg = [](const segment& s) {
    return json{{"length", s.length},
                {"mass", s.mass},
                {"com", s.com},
                {"inertia_transverse", s.inertia_transverse},
                {"inertia_longitudinal", s.inertia_longitudinal}};
  };
  json muscles = json::array();
  for (int m = 0; m < n_muscles; ++m)
    muscles.push_back({{"name", p.muscles[m].name},
                       {"max_force", p.muscles[m].max_force},
                       {"optimal_length", p.muscles[m].optimal_length},
                       {"moment_arm", {p.moment_arm(0, m), p.moment_arm(1, m), p.moment_arm(2, m)}}});
  const auto& w = gen.weights;
  return json{{"upper_arm", seg(p.upper_arm)},
              {"forearm", seg(p.forearm)},
              {"gravity", p.gravity},
              {"damping", {p.damping[0], p.damping[1], p.damping[2]}},
              {"lower_limit", {p.lower_limit[0], p.lower_limit[1], p.lower_limit[2]}},
              {"upper_limit", {p.upper_limit[0], p.upper_limit[1], p.upper_limit[2]}},
              {"muscles", muscles},
              {"optimal_posture", {p.optimal_posture[0], p.optimal_posture[1], p.optimal_posture[2]}},
              {"force_length_width", p.force_length_width},
              {"activation_time", p.activation_time},
              {"deactivation_time", p.deactivation_time},
              {"residual_limit", p.residual_limit},
              {"weights",
               {{"effort", w.effort},
                {"residual", w.residual},
                {"smoothness", w.smoothness},
                {"position", w.position},
                {"velocity", w.velocity},
                {"acceleration", w.acceleration},
                {"limits", w.limits},
                {"limit_margin", w.limit_margin},
                {"bounds", w.bounds}}},
              {"tolerance", gen.tolerance}};
}

std::optional<std::string> write_csv(const fs::path& path, const std::string& label,
                                     const std::vector<const std::vector<double>*>& qs,
                                     const std::vector<double>& wrist, const std::vector<double>& target,
                                     const std::vector<bool>& is_test, std::size_t n, std::size_t samples) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::ofstream out(path, std::ios::trunc);
  out << "traj,t,q1,q2,q3,wrist_x,wrist_y,wrist_z,target_x,target_y,target_z,split\n";
  std::string line;
  for (std::size_t m = 0; m < qs.size(); ++m) {
    const std::vector<double>& q = *qs[m];
    for (std::size_t k = 0; k < n; ++k) {
      for (std::size_t t = 0; t < samples; ++t) {
        std::size_t i = (k * samples + t) * 3;
        line = fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", m * n + k, t, shortest(q[i]),
                           shortest(q[i + 1]), shortest(q[i + 2]), shortest(wrist[i]), shortest(wrist[i + 1]),
                           shortest(wrist[i + 2]), shortest(target[3 * k]), shortest(target[3 * k + 1]),
                           shortest(target[3 * k + 2]), is_test[k] ? "test" : "train");
        out << line;
      }
    }
  }
  out.close();
  if (!out) return fmt::format("cannot write '{}' (label {})", path.string(), label);
  return std::nullopt;
}

}  // namespace

std::vector<std::pair<std::string, std::vector<int>>> dataset_definitions(const std::vector<int>& noise) {
  std::vector<std::pair<std::string, std::vector<int>>> out;
  for (int p : noise) out.push_back({fmt::format("D-{}", p), {p}});
  auto has = [&](int p) { return std::find(noise.begin(), noise.end(), p) != noise.end(); };
  if (has(0) && has(10) && has(30)) out.push_back({"D-0-10-30", {0, 10, 30}});
  return out;
}

vec3 add_noise(std::vector<double>& q, int percent, std::uint64_t seed, std::string_view label,
               std::size_t trajectory) {
  const std::size_t samples = q.size() / 3;
  vec3 half_width = vec3::Zero();
  if (percent == 0 || samples == 0) return half_width;
  for (int j = 0; j < 3; ++j) {
    double lo = q[j], hi = q[j];
    for (std::size_t t = 0; t < samples; ++t) {
      lo = std::min(lo, q[3 * t + j]);
      hi = std::max(hi, q[3 * t + j]);
    }
    half_width[j] = percent / 100.0 * (hi - lo);
  }
  runtime::splitmix64_stream rng{stream_key(seed, "noise", label, static_cast<std::uint64_t>(percent), trajectory)};
  for (std::size_t t = 0; t < samples; ++t)
    for (int j = 0; j < 3; ++j) q[3 * t + j] += (2.0 * rng.uniform() - 1.0) * half_width[j];
  return half_width;
}

std::vector<std::size_t> test_split(std::size_t count, double fraction, std::uint64_t seed,
                                    std::string_view label) {
  std::vector<std::size_t> idx(count);
  for (std::size_t i = 0; i < count; ++i) idx[i] = i;
  runtime::splitmix64_stream rng{stream_key(seed, "split", label, 0, 0)};
  for (std::size_t i = count; i > 1; --i) {
    std::size_t j = static_cast<std::size_t>(rng.next() % i);  // Fisher-Yates, modulo bias < 2^-50
    std::swap(idx[i - 1], idx[j]);
  }
  std::size_t n_test = static_cast<std::size_t>(std::llround(fraction * static_cast<double>(count)));
  idx.resize(std::min(n_test, count));
  std::sort(idx.begin(), idx.end());
  return idx;
}

std::optional<std::string> write_dataset(const fs::path& out, const arm_model& arm,
                                         const generation_options& gen, const generation_result& result,
                                         const write_options& opt) {
  if (result.failed > 0)
    return fmt::format("{} reaches failed; no data set is written", result.failed);
  std::error_code ec;
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec)))
    return fmt::format("'{}' already exists and is not an empty directory", out.string());
  fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(parent, ec))
    return fmt::format("cannot write '{}': '{}' is not a directory", out.string(), parent.string());
  std::string tmpl = (parent / ("." + out.filename().string() + ".tmp-XXXXXX")).string();
  if (!mkdtemp(tmpl.data()))
    return fmt::format("cannot create a directory in '{}': {}", parent.string(), std::strerror(errno));
  fs::path tmp(tmpl);
  auto fail = [&](std::string why) -> std::optional<std::string> {
    std::error_code e2;
    fs::remove_all(tmp, e2);
    return why;
  };

  std::vector<int> levels = opt.noise;
  if (std::find(levels.begin(), levels.end(), 0) == levels.end()) levels.insert(levels.begin(), 0);
  const std::size_t n = static_cast<std::size_t>(gen.per_label);
  const std::size_t samples = result.labels.empty() || result.labels[0].reaches.empty()
                                  ? 0 : result.labels[0].reaches[0].x.size();
  const std::size_t steps = samples > 0 ? samples - 1 : 0;
  const auto definitions = dataset_definitions(levels);

  array_writer aw{tmp, json::array(), {}};
  json split_test = json::object();
  json labels = json::array();
  for (const auto& lr : result.labels) {
    const std::string& L = lr.label;
    labels.push_back(L);
    std::vector<double> q(n * samples * 3), qdot(n * samples * 3), wrist(n * samples * 3), target(n * 3),
        solver(n * 4);
    std::vector<float> act(n * samples * n_muscles), exc(n * steps * n_muscles), res(n * steps * n_residuals);
    for (std::size_t k = 0; k < n; ++k) {
      const reach_record& r = lr.reaches[k];
      for (std::size_t t = 0; t < samples; ++t) {
        const state& x = r.x[t];
        vec3 w = arm.wrist(joint_angles(x));
        for (int j = 0; j < 3; ++j) {
          q[(k * samples + t) * 3 + j] = x[j];
          qdot[(k * samples + t) * 3 + j] = x[3 + j];
          wrist[(k * samples + t) * 3 + j] = w[j];
        }
        for (int m = 0; m < n_muscles; ++m) act[(k * samples + t) * n_muscles + m] = static_cast<float>(x[6 + m]);
      }
      for (std::size_t t = 0; t < steps; ++t) {
        for (int m = 0; m < n_muscles; ++m) exc[(k * steps + t) * n_muscles + m] = static_cast<float>(r.u[t][m]);
        for (int j = 0; j < n_residuals; ++j)
          res[(k * steps + t) * n_residuals + j] = static_cast<float>(r.u[t][n_muscles + j]);
      }
      for (int j = 0; j < 3; ++j) target[3 * k + j] = r.target[j];
      solver[4 * k + 0] = r.final_error;
      solver[4 * k + 1] = r.final_speed;
      solver[4 * k + 2] = r.cost;
      solver[4 * k + 3] = r.iterations;
    }
    aw.write(L, "q", 0, L + "/q.f64", q, {n, samples, 3});
    aw.write(L, "qdot", 0, L + "/qdot.f64", qdot, {n, samples, 3});
    aw.write(L, "wrist", 0, L + "/wrist.f64", wrist, {n, samples, 3});
    aw.write(L, "target", 0, L + "/target.f64", target, {n, 3});
    aw.write(L, "activation", 0, L + "/activation.f32", act, {n, samples, static_cast<std::size_t>(n_muscles)});
    aw.write(L, "excitation", 0, L + "/excitation.f32", exc, {n, steps, static_cast<std::size_t>(n_muscles)});
    aw.write(L, "residual", 0, L + "/residual.f32", res, {n, steps, static_cast<std::size_t>(n_residuals)});
    aw.write(L, "solver", 0, L + "/solver.f64", solver, {n, 4});
    std::map<int, std::vector<double>> noisy;
    noisy[0] = q;
    for (int p : levels) {
      if (p == 0) continue;
      std::vector<double> qn = q, amp(n * 3);
      for (std::size_t k = 0; k < n; ++k) {
        std::vector<double> one(qn.begin() + static_cast<std::ptrdiff_t>(k * samples * 3),
                                qn.begin() + static_cast<std::ptrdiff_t>((k + 1) * samples * 3));
        vec3 a = add_noise(one, p, opt.seed, L, k);
        std::copy(one.begin(), one.end(), qn.begin() + static_cast<std::ptrdiff_t>(k * samples * 3));
        for (int j = 0; j < 3; ++j) amp[3 * k + j] = a[j];
      }
      aw.write(L, "q", p, fmt::format("{}/q_noise{}.f64", L, p), qn, {n, samples, 3});
      aw.write(L, "noise_amplitude", p, fmt::format("{}/noise_amplitude{}.f64", L, p), amp, {n, 3});
      noisy[p] = std::move(qn);
    }
    std::vector<std::size_t> test = test_split(n, opt.test_fraction, opt.seed, L);
    split_test[L] = test;
    if (opt.csv) {
      std::vector<bool> is_test(n, false);
      for (std::size_t k : test) is_test[k] = true;
      for (const auto& [name, pool] : definitions) {
        std::vector<const std::vector<double>*> qs;
        for (int p : pool) qs.push_back(&noisy[p]);
        if (auto e = write_csv(tmp / "csv" / name / (L + ".csv"), L, qs, wrist, target, is_test, n, samples))
          return fail(*e);
      }
    }
    if (!aw.error.empty()) return fail(aw.error);
  }

  json datasets = json::array();
  for (const auto& [name, pool] : definitions) datasets.push_back({{"name", name}, {"noise", pool}});
  json volumes = json::object();
  for (const auto& v : gen.volumes)
    volumes[v.name] = {{"centre", {v.centre[0], v.centre[1], v.centre[2]}}, {"side", v.side}, {"grid", v.grid}};
  json manifest = {
      {"format", std::string(runtime::dataset_format)},
      {"version", runtime::dataset_version},
      {"generator", fmt::format("maherp simulate {}", maherp::version)},
      {"dt", sample_period},
      {"samples", samples},
      {"joints", {"q1", "q2", "q3"}},
      {"frame", "shoulder frame: origin at the glenohumeral joint, x forward, y left, z up; metres, radians"},
      {"per_label", n},
      {"seed", opt.seed},
      {"labels", labels},
      {"initial_posture", {gen.initial_posture[0], gen.initial_posture[1], gen.initial_posture[2]}},
      {"volumes", volumes},
      {"noise",
       {{"levels", levels},
        {"distribution", "uniform"},
        {"amplitude", "half_width"},
        {"description",
         "q_noisy = q + e, e ~ U[-h, h] independently per sample and joint, h = p/100 * (max q_j - min q_j) "
         "over the trajectory; positions stay noise-free"}}},
      {"datasets", datasets},
      {"split", {{"test_fraction", opt.test_fraction}, {"seed", opt.seed}, {"test", split_test}}},
      {"arrays", aw.entries},
      {"model", model_json(arm, gen)},
      {"summary",
       {{"reaches", result.solved},
        {"failed", result.failed},
        {"retried", result.retried},
        {"worst_final_error", result.worst_error}}}};
  std::string text = manifest.dump(2) + "\n";
  {
    std::ofstream mf(tmp / "manifest.json", std::ios::trunc | std::ios::binary);
    mf << text;
    mf.close();
    if (!mf) return fail(fmt::format("cannot write '{}'", (tmp / "manifest.json").string()));
  }
  // Make the directory's permissions those of a normally created one (mkdtemp uses 0700).
  mode_t mask = ::umask(0);
  ::umask(mask);
  fs::permissions(tmp, static_cast<fs::perms>(0777 & ~mask), ec);
  if (fs::exists(out, ec)) fs::remove(out, ec);  // an empty directory, checked above
  if (std::rename(tmp.c_str(), out.c_str()) != 0)
    return fail(fmt::format("cannot move the data set into '{}': {}", out.string(), std::strerror(errno)));
  return std::nullopt;
}

}  // namespace maherp::sim
