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
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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

const json& field(const json& obj, const char* name, const std::string& where) {
  if (!obj.is_object()) throw bad(fmt::format("{} is not an object", where));
  auto it = obj.find(name);
  if (it == obj.end()) throw bad(fmt::format("{} has no field '{}'", where, name));
  return *it;
}

std::string get_string(const json& obj, const char* name, const std::string& where) {
  const json& v = field(obj, name, where);
  if (!v.is_string()) throw bad(fmt::format("{}.{} must be a string", where, name));
  return v.get<std::string>();
}

long long get_int(const json& obj, const char* name, const std::string& where, long long lo,
                  long long hi) {
  const json& v = field(obj, name, where);
  if (!v.is_number_integer()) throw bad(fmt::format("{}.{} must be an integer", where, name));
  long long x = v.is_number_unsigned() ? static_cast<long long>(std::min<std::uint64_t>(
                                             v.get<std::uint64_t>(), std::numeric_limits<long long>::max()))
                                       : v.get<long long>();
  if (x < lo || x > hi) throw bad(fmt::format("{}.{} = {} is out of range [{}, {}]", where, name, x, lo, hi));
  return x;
}

std::vector<int> int_list(const json& v, const std::string& where, int lo, int hi) {
  if (!v.is_array()) throw bad(fmt::format("{} must be an array", where));
  std::vector<int> out;
  for (const auto& e : v) {
    if (!e.is_number_integer()) throw bad(fmt::format("{} must hold integers", where));
    long long x = e.get<long long>();
    if (x < lo || x > hi) throw bad(fmt::format("{} holds {}, outside [{}, {}]", where, x, lo, hi));
    out.push_back(static_cast<int>(x));
  }
  return out;
}

bool safe_relative(const std::string& file) {
  if (file.empty() || file.front() == '/' || file.find('\\') != std::string::npos) return false;
  std::filesystem::path p(file);
  for (const auto& part : p)
    if (part == ".." || part == ".") return false;
  return true;
}

dataset_manifest parse_manifest(const json& m) {
  const std::string top = "manifest";
  dataset_manifest out;
  if (!m.is_object()) throw bad("the manifest is not a JSON object");
  std::string format = get_string(m, "format", top);
  if (format != dataset_format)
    throw bad(fmt::format("format is '{}', expected '{}'", format, dataset_format));
  out.version = static_cast<int>(get_int(m, "version", top, 0, 1000000));
  if (out.version != dataset_version)
    throw bad(fmt::format("version {} is not supported (this reader reads version {})", out.version,
                          dataset_version));
  const json& dt = field(m, "dt", top);
  if (!dt.is_number() || !(dt.get<double>() > 0) || !std::isfinite(dt.get<double>()))
    throw bad("dt must be a positive number");
  out.dt = dt.get<double>();
  out.samples = static_cast<std::size_t>(get_int(m, "samples", top, 1, 1000000));
  out.per_label = static_cast<std::size_t>(get_int(m, "per_label", top, 1, 100000000));
  const json& seed = field(m, "seed", top);
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<long long>() >= 0))
    throw bad("seed must be a non-negative integer");
  out.seed = seed.get<std::uint64_t>();
  const json& joints = field(m, "joints", top);
  if (!joints.is_array() || joints.size() != 3) throw bad("joints must list three names");
  for (const auto& j : joints) {
    if (!j.is_string()) throw bad("joints must be strings");
    out.joints.push_back(j.get<std::string>());
  }
  const json& labels = field(m, "labels", top);
  if (!labels.is_array() || labels.empty()) throw bad("labels must be a non-empty array");
  std::set<std::string> seen;
  for (const auto& l : labels) {
    if (!l.is_string()) throw bad("labels must be strings");
    if (!seen.insert(l.get<std::string>()).second)
      throw bad(fmt::format("label '{}' is listed twice", l.get<std::string>()));
    out.labels.push_back(l.get<std::string>());
  }
  const json& noise = field(m, "noise", top);
  out.noise_levels = int_list(field(noise, "levels", "noise"), "noise.levels", 0, 100);
  if (out.noise_levels.empty()) throw bad("noise.levels is empty");
  if (std::set<int>(out.noise_levels.begin(), out.noise_levels.end()).size() != out.noise_levels.size())
    throw bad("noise.levels repeats a level");
  const json& sets = field(m, "datasets", top);
  if (!sets.is_array() || sets.empty()) throw bad("datasets must be a non-empty array");
  for (const auto& d : sets) {
    dataset_definition def;
    def.name = get_string(d, "name", "datasets[]");
    def.noise = int_list(field(d, "noise", "datasets[]"), "datasets[].noise", 0, 100);
    if (def.noise.empty()) throw bad(fmt::format("data set '{}' pools no noise level", def.name));
    for (int p : def.noise)
      if (std::find(out.noise_levels.begin(), out.noise_levels.end(), p) == out.noise_levels.end())
        throw bad(fmt::format("data set '{}' uses noise level {} that noise.levels lacks", def.name, p));
    out.datasets.push_back(def);
  }
  const json& split = field(m, "split", top);
  const json& test = field(split, "test", "split");
  if (!test.is_object()) throw bad("split.test must be an object keyed by label");
  for (const auto& l : out.labels) {
    auto it = test.find(l);
    if (it == test.end()) throw bad(fmt::format("split.test has no entry for label '{}'", l));
    std::vector<int> idx = int_list(*it, "split.test." + l, 0,
                                    static_cast<int>(std::min<std::size_t>(out.per_label - 1, 1u << 30)));
    std::vector<std::size_t> v(idx.begin(), idx.end());
    if (!std::is_sorted(v.begin(), v.end()) || std::adjacent_find(v.begin(), v.end()) != v.end())
      throw bad(fmt::format("split.test.{} must be strictly increasing", l));
    out.test.push_back(std::move(v));
  }
  const json& arrays = field(m, "arrays", top);
  if (!arrays.is_array()) throw bad("arrays must be an array");
  for (const auto& a : arrays) {
    dataset_array d;
    d.label = get_string(a, "label", "arrays[]");
    d.name = get_string(a, "name", "arrays[]");
    d.noise = static_cast<int>(get_int(a, "noise", "arrays[]", 0, 100));
    d.file = get_string(a, "file", "arrays[]");
    if (!safe_relative(d.file))
      throw bad(fmt::format("array file '{}' must be a relative path inside the data set", d.file));
    d.dtype = get_string(a, "dtype", "arrays[]");
    if (d.dtype != "float64" && d.dtype != "float32")
      throw bad(fmt::format("array '{}' has dtype '{}' (float64 or float32 expected)", d.file, d.dtype));
    const json& shape = field(a, "shape", "arrays[]");
    if (!shape.is_array() || shape.empty() || shape.size() > 4)
      throw bad(fmt::format("array '{}' needs a shape of one to four dimensions", d.file));
    for (const auto& s : shape) {
      if (!s.is_number_integer() || s.get<long long>() <= 0 || s.get<long long>() > (1LL << 32))
        throw bad(fmt::format("array '{}' has a bad dimension in its shape", d.file));
      d.shape.push_back(s.get<std::size_t>());
    }
    d.checksum = get_string(a, "checksum", "arrays[]");
    if (d.checksum.size() != 24 || d.checksum.rfind("fnv1a64:", 0) != 0)
      throw bad(fmt::format("array '{}' has a malformed checksum '{}'", d.file, d.checksum));
    if (std::find(out.labels.begin(), out.labels.end(), d.label) == out.labels.end())
      throw bad(fmt::format("array '{}' belongs to unknown label '{}'", d.file, d.label));
    out.arrays.push_back(std::move(d));
  }
  // The arrays every data set needs, with consistent shapes.
  for (const auto& l : out.labels) {
    auto need = [&](const char* name, int level, std::vector<std::size_t> shape) {
      const dataset_array* a = out.find(l, name, level);
      if (!a) throw bad(fmt::format("no array '{}' (noise {}) for label '{}'", name, level, l));
      if (a->shape != shape || a->dtype != "float64")
        throw bad(fmt::format("array '{}' must be float64 of shape [{}]", a->file, fmt::join(shape, ", ")));
    };
    need("wrist", 0, {out.per_label, out.samples, 3});
    need("target", 0, {out.per_label, 3});
    for (int p : out.noise_levels) need("q", p, {out.per_label, out.samples, 3});
  }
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

dataset_result<dataset_manifest> read_dataset_manifest(const std::filesystem::path& dir) {
  dataset_result<dataset_manifest> r;
  auto path = dir / "manifest.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    r.error = fmt::format("cannot open '{}'", path.string());
    return r;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  json m = json::parse(ss.str(), nullptr, false);
  if (m.is_discarded()) {
    r.error = fmt::format("'{}' is not valid JSON", path.string());
    return r;
  }
  try {
    r.value = parse_manifest(m);
  } catch (const bad& e) {
    r.error = fmt::format("'{}': {}", path.string(), e.what());
  } catch (const json::exception& e) {
    r.error = fmt::format("'{}': {}", path.string(), e.what());
  }
  return r;
}

dataset_result<dataset> load_dataset(const std::filesystem::path& dir, std::string_view name) {
  dataset_result<dataset> r;
  auto m = read_dataset_manifest(dir);
  if (!m) {
    r.error = m.error;
    return r;
  }
  const dataset_manifest& man = *m.value;
  const dataset_definition* def = nullptr;
  for (const auto& d : man.datasets)
    if (d.name == name) def = &d;
  if (!def) {
    std::vector<std::string> names;
    for (const auto& d : man.datasets) names.push_back(d.name);
    r.error = fmt::format("'{}' holds no data set '{}' (it has {})", dir.string(), name, fmt::join(names, ", "));
    return r;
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
    r.value = std::move(out);
  } catch (const bad& e) {
    r.error = e.what();
  } catch (const std::bad_alloc&) {
    r.error = fmt::format("'{}' is too large to load", dir.string());
  }
  return r;
}

std::optional<std::string> verify_dataset(const std::filesystem::path& dir) {
  auto m = read_dataset_manifest(dir);
  if (!m) return m.error;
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
