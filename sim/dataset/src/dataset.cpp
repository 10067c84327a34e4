// Reading and validating "maherp.dataset" directories: manifest first, then every array against
// its declared shape and checksum. Bad input yields a message, never an exception or a crash.
#include "maherp/runtime/dataset.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "maherp/runtime/detail/json_reader.hpp"
#include "maherp/runtime/read_file.hpp"

namespace maherp::runtime {

std::string checksum_string(std::uint64_t hash) { return fmt::format("fnv1a64:{:016x}", hash); }

const dataset_array* dataset_manifest::find(std::string_view label, std::string_view name,
                                            int noise) const {
  for (const auto& a : arrays)
    if (a.label == label && a.name == name && a.noise == noise) return &a;
  return nullptr;
}

const dataset_label* dataset::find(std::string_view label) const {
  for (const auto& l : labels)
    if (l.name == label) return &l;
  return nullptr;
}

namespace {

using json = nlohmann::json;

struct bad : std::runtime_error {
  using std::runtime_error::runtime_error;
};

bool safe_relative(const std::string& file) {
  if (file.empty() || file.front() == '/' || file.find('\\') != std::string::npos) return false;
  std::filesystem::path p(file);
  for (const auto& part : p)
    if (part == ".." || part == ".") return false;
  return true;
}

using detail::json_object;
using detail::pointer_child;
using detail::problem_sink;

// A pointer to `key` in the object at `at`, or to element `i` of the array at `at`.
std::string at(const std::string& base, std::string_view key) {
  return pointer_child(base, key);
}
std::string at(const std::string& base, std::size_t i) {
  return pointer_child(base, i);
}

constexpr std::int64_t max_noise = 100;

std::optional<std::vector<int>> noise_list(const json_object& o, std::string_view key) {
  auto xs = o.integers(key, 0, max_noise);
  if (!xs) return std::nullopt;
  return std::vector<int>(xs->begin(), xs->end());
}

// Reads the manifest's fields (problems into the sink, each at its JSON pointer), then, when every
// field was read, the rules between them (noise levels, splits, the arrays every set needs).
std::optional<dataset_manifest> parse_manifest(const json& m, problem_sink& sink) {
  dataset_manifest out;
  json_object doc(m, "", sink,
                  {"format", "version", "generator", "dt", "samples", "joints", "frame",
                   "per_label", "seed", "labels", "initial_posture", "volumes", "noise", "datasets",
                   "split", "arrays", "model", "summary"},
                  detail::extensions::ignored, "a JSON object");
  if (!doc.ok()) return std::nullopt;
  auto format = doc.string("format");
  if (!format) return std::nullopt;
  if (*format != dataset_format) {
    sink.add("/format", fmt::format("is '{}', expected '{}'", *format, dataset_format));
    return std::nullopt;  // another kind of file: the rest would only be noise
  }
  auto version = doc.integer("version", 0, 1000000);
  if (!version) return std::nullopt;
  if (*version != dataset_version) {
    sink.add("/version", fmt::format("version {} is not supported (this reader reads version {})",
                                     *version, dataset_version));
    return std::nullopt;
  }
  out.version = static_cast<int>(*version);
  if (auto dt = doc.number("dt")) {
    if (*dt > 0) {
      out.dt = *dt;
    } else {
      sink.add("/dt", fmt::format("must be a positive number of seconds, not {}", *dt));
    }
  }
  if (auto n = doc.integer("samples", 1, 1000000)) out.samples = static_cast<std::size_t>(*n);
  if (auto n = doc.integer("per_label", 1, 100000000)) out.per_label = static_cast<std::size_t>(*n);
  if (const json* seed = doc.required("seed")) {
    if (seed->is_number_unsigned()) {
      out.seed = seed->get<std::uint64_t>();
    } else if (auto x = detail::read_integer(*seed, "/seed", sink, 0,
                                             std::numeric_limits<std::int64_t>::max())) {
      out.seed = static_cast<std::uint64_t>(*x);
    }
  }
  if (auto joints = doc.strings("joints")) {
    if (joints->size() != 3) {
      sink.add("/joints", fmt::format("must list three names, not {}", joints->size()));
    } else {
      out.joints = std::move(*joints);
    }
  }
  if (auto labels = doc.strings("labels")) {
    if (labels->empty()) sink.add("/labels", "must name at least one label");
    std::set<std::string> seen;
    for (std::size_t i = 0; i < labels->size(); ++i) {
      if (!seen.insert((*labels)[i]).second) {
        sink.add(at("/labels", i), fmt::format("label '{}' is listed twice", (*labels)[i]));
      }
    }
    out.labels = std::move(*labels);
  }
  auto noise = doc.object("noise", {"levels", "distribution", "amplitude", "description"});
  if (auto levels = noise_list(noise, "levels")) {
    if (levels->empty()) sink.add("/noise/levels", "must name at least one noise level");
    if (std::set<int>(levels->begin(), levels->end()).size() != levels->size()) {
      sink.add("/noise/levels", "repeats a level");
    }
    out.noise_levels = std::move(*levels);
  }
  if (const json* sets = doc.array("datasets")) {
    if (sets->empty()) sink.add("/datasets", "must name at least one data set");
    for (std::size_t i = 0; i < sets->size() && !sink.full(); ++i) {
      json_object d((*sets)[i], at("/datasets", i), sink, {"name", "noise"});
      dataset_definition def;
      auto name = d.string("name");
      auto pool = noise_list(d, "noise");
      if (!name || !pool) continue;
      def.name = std::move(*name);
      def.noise = std::move(*pool);
      if (def.noise.empty()) {
        sink.add(d.at("noise"), fmt::format("data set '{}' pools no noise level", def.name));
      }
      for (std::size_t k = 0; k < def.noise.size(); ++k) {
        if (std::find(out.noise_levels.begin(), out.noise_levels.end(), def.noise[k]) ==
            out.noise_levels.end()) {
          sink.add(at(d.at("noise"), k),
                   fmt::format("data set '{}' uses noise level {} that noise.levels lacks",
                               def.name, def.noise[k]));
        }
      }
      out.datasets.push_back(std::move(def));
    }
  }
  auto split = doc.object("split", {"test_fraction", "seed", "test"});
  // The test split: one entry per label, keyed by label name (any name may be a key).
  if (const json* test = split.required("test")) {
    const std::string tw = split.at("test");
    if (detail::read_object(*test, tw, sink, "an object keyed by label")) {
      for (auto it = test->begin(); it != test->end(); ++it) {
        if (std::find(out.labels.begin(), out.labels.end(), it.key()) == out.labels.end()) {
          sink.add_soft(at(tw, it.key()),
                        fmt::format("split.test names '{}', which is not a label", it.key()));
        }
      }
      const std::int64_t last =
          out.per_label > 0
              ? static_cast<std::int64_t>(std::min<std::size_t>(out.per_label - 1, 1u << 30))
              : 0;
      for (const auto& l : out.labels) {
        auto it = test->find(l);
        if (it == test->end()) {
          sink.add(tw, fmt::format("split.test has no entry for label '{}'", l));
          out.test.emplace_back();
          continue;
        }
        const std::string lw = at(tw, l);
        auto idx = detail::read_integers(*it, lw, sink, 0, last);
        std::vector<std::size_t> v;
        if (idx) v.assign(idx->begin(), idx->end());
        if (!std::is_sorted(v.begin(), v.end()) ||
            std::adjacent_find(v.begin(), v.end()) != v.end()) {
          sink.add(lw, fmt::format("split.test.{} must be strictly increasing", l));
        }
        out.test.push_back(std::move(v));
      }
    }
  }
  if (const json* arrays = doc.array("arrays")) {
    for (std::size_t i = 0; i < arrays->size() && !sink.full(); ++i) {
      json_object a((*arrays)[i], at("/arrays", i), sink,
                    {"label", "name", "noise", "file", "dtype", "shape", "checksum"});
      if (!a.ok()) continue;
      dataset_array d;
      auto label = a.string("label");
      auto name = a.string("name");
      auto level = a.integer("noise", 0, max_noise);
      auto file = a.string("file");
      auto dtype = a.string("dtype");
      auto shape = a.integers("shape", 1, std::int64_t{1} << 32);
      auto checksum = a.string("checksum");
      if (file && !safe_relative(*file)) {
        sink.add(a.at("file"),
                 fmt::format("array file '{}' must be a relative path inside the data set", *file));
      }
      if (dtype && *dtype != "float64" && *dtype != "float32") {
        sink.add(a.at("dtype"), fmt::format("dtype is '{}' (float64 or float32 expected)", *dtype));
      }
      if (shape && (shape->empty() || shape->size() > 4)) {
        sink.add(a.at("shape"), "needs one to four dimensions");
      }
      if (checksum && (checksum->size() != 24 || checksum->rfind("fnv1a64:", 0) != 0)) {
        sink.add(a.at("checksum"),
                 fmt::format("malformed checksum '{}' (fnv1a64: and 16 hex digits)", *checksum));
      }
      if (label && std::find(out.labels.begin(), out.labels.end(), *label) == out.labels.end()) {
        sink.add(a.at("label"), fmt::format("'{}' is not one of the labels", *label));
      }
      if (!label || !name || !level || !file || !dtype || !shape || !checksum) continue;
      d.label = std::move(*label);
      d.name = std::move(*name);
      d.noise = static_cast<int>(*level);
      d.file = std::move(*file);
      d.dtype = std::move(*dtype);
      d.shape.assign(shape->begin(), shape->end());
      d.checksum = std::move(*checksum);
      out.arrays.push_back(std::move(d));
    }
  }
  if (!sink.values_sound()) return std::nullopt;
  // The arrays every data set needs, with consistent shapes.
  for (const auto& l : out.labels) {
    auto need = [&](const char* name, int level, std::vector<std::size_t> shape) {
      const dataset_array* a = out.find(l, name, level);
      if (!a) {
        sink.add("/arrays", fmt::format("no array '{}' (noise {}) for label '{}'", name, level, l));
      } else if (a->shape != shape || a->dtype != "float64") {
        const auto i = static_cast<std::size_t>(a - out.arrays.data());
        sink.add(at("/arrays", i), fmt::format("array '{}' must be float64 of shape [{}]", a->file,
                                               fmt::join(shape, ", ")));
      }
    };
    need("wrist", 0, {out.per_label, out.samples, 3});
    need("target", 0, {out.per_label, 3});
    for (int p : out.noise_levels) need("q", p, {out.per_label, out.samples, 3});
  }
  if (!sink.empty()) return std::nullopt;
  return out;
}

std::size_t element_size(const std::string& dtype) { return dtype == "float32" ? 4 : 8; }

// Reads one array, checking its size, checksum and that every value is finite.
std::vector<double> read_array(const std::filesystem::path& dir, const dataset_array& a) {
  std::size_t count = 1;
  for (std::size_t d : a.shape) {
    if (count > (std::numeric_limits<std::size_t>::max() / 16) / d)
      throw bad(fmt::format("array '{}' is too large", a.file));
    count *= d;
  }
  const std::size_t bytes = count * element_size(a.dtype);
  std::error_code ec;
  auto path = dir / a.file;
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw bad(fmt::format("cannot read array file '{}': {}", path.string(), ec.message()));
  if (size != bytes)
    throw bad(fmt::format("array file '{}' has {} bytes, its shape [{}] needs {}", path.string(), size,
                          fmt::join(a.shape, ", "), bytes));
  std::ifstream in(path, std::ios::binary);
  std::string raw(bytes, '\0');
  if (!in || !in.read(raw.data(), static_cast<std::streamsize>(bytes)))
    throw bad(fmt::format("cannot read array file '{}'", path.string()));
  std::string sum = checksum_string(fnv1a64(raw));
  if (sum != a.checksum)
    throw bad(fmt::format("array file '{}' is corrupt: checksum {} but the manifest says {}",
                          path.string(), sum, a.checksum));
  std::vector<double> out(count);
  // Little-endian on disk; this reader assumes a little-endian host (checked at compile time).
  static_assert(std::endian::native == std::endian::little, "big-endian hosts need byte swapping");
  if (a.dtype == "float64") {
    std::memcpy(out.data(), raw.data(), bytes);
  } else {
    for (std::size_t i = 0; i < count; ++i) {
      float f;
      std::memcpy(&f, raw.data() + 4 * i, 4);
      out[i] = f;
    }
  }
  for (double v : out)
    if (!std::isfinite(v)) throw bad(fmt::format("array file '{}' holds a non-finite value", path.string()));
  return out;
}

}  // namespace

result<dataset_manifest> read_dataset_manifest(const std::filesystem::path& dir) {
  auto path = dir / "manifest.json";
  result<std::string> text = read_file(path);
  if (!text) return result<dataset_manifest>::fail(text);
  problem_sink sink;
  std::optional<dataset_manifest> manifest;
  if (std::optional<json> m = detail::parse_json(*text, sink)) {
    manifest = parse_manifest(*m, sink);
  }
  if (manifest && sink.empty()) return result<dataset_manifest>::ok(std::move(*manifest));
  // One problem per field, each naming the file (a data set is read by its folder).
  std::vector<problem> problems;
  for (const auto& p : sink.problems()) {
    problems.push_back(problem{
        {},
        p.location.empty() ? fmt::format("'{}': {}", path.string(), p.reason)
                           : fmt::format("'{}': {}: {}", path.string(), p.location, p.reason)});
  }
  return result<dataset_manifest>::fail(std::move(problems));
}

result<dataset> load_dataset(const std::filesystem::path& dir, std::string_view name) {
  auto m = read_dataset_manifest(dir);
  if (!m) return result<dataset>::fail(m);
  const dataset_manifest& man = *m.value;
  const dataset_definition* def = nullptr;
  for (const auto& d : man.datasets)
    if (d.name == name) def = &d;
  if (!def) {
    std::vector<std::string> names;
    for (const auto& d : man.datasets) names.push_back(d.name);
    return result<dataset>::fail(fmt::format("'{}' holds no data set '{}' (it has {})",
                                             dir.string(), name, fmt::join(names, ", ")));
  }
  try {
    dataset out;
    out.name = def->name;
    out.dt = man.dt;
    out.samples = man.samples;
    out.joints = man.joints;
    const std::size_t n = man.per_label, block = man.per_label * man.samples * 3;
    for (std::size_t li = 0; li < man.labels.size(); ++li) {
      const std::string& l = man.labels[li];
      dataset_label lab;
      lab.name = l;
      lab.count = n * def->noise.size();
      std::vector<double> wrist = read_array(dir, *man.find(l, "wrist"));
      std::vector<double> target = read_array(dir, *man.find(l, "target"));
      std::vector<bool> is_test(n, false);
      for (std::size_t k : man.test[li]) is_test[k] = true;
      lab.q.reserve(block * def->noise.size());
      for (int p : def->noise) {
        std::vector<double> q = read_array(dir, *man.find(l, "q", p));
        lab.q.insert(lab.q.end(), q.begin(), q.end());
        lab.wrist.insert(lab.wrist.end(), wrist.begin(), wrist.end());
        lab.target.insert(lab.target.end(), target.begin(), target.end());
        for (std::size_t k = 0; k < n; ++k) {
          lab.noise.push_back(p);
          lab.source.push_back(k);
          lab.test.push_back(is_test[k]);
        }
      }
      out.labels.push_back(std::move(lab));
    }
    return result<dataset>::ok(std::move(out));
  } catch (const bad& e) {
    return result<dataset>::fail(std::string(e.what()));
  } catch (const std::bad_alloc&) {
    return result<dataset>::fail(fmt::format("'{}' is too large to load", dir.string()));
  }
}

std::optional<std::string> verify_dataset(const std::filesystem::path& dir) {
  auto m = read_dataset_manifest(dir);
  if (!m) return m.error();
  try {
    for (const auto& a : m.value->arrays) read_array(dir, a);
  } catch (const bad& e) {
    return std::string(e.what());
  } catch (const std::bad_alloc&) {
    return fmt::format("'{}' is too large to verify", dir.string());
  }
  return std::nullopt;
}

}  // namespace maherp::runtime
