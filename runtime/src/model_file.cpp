// Safetensors-layout model files: validating decoder and encoder (docs/models.md).
#include "maherp/runtime/model_file.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "maherp/runtime/atomic_file.hpp"

namespace maherp::runtime {

namespace {

static_assert(std::endian::native == std::endian::little, "model files are little-endian");

// Headers above this are refused before parsing (safetensors' own limit is 100 MB).
constexpr std::uint64_t max_header_bytes = 100u << 20;

// One tensor entry of the header, before its data is read.
struct header_entry {
  std::string name;
  std::string dtype;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
};

struct parsed_header {
  std::vector<header_entry> entries;  // in the header's order
  std::map<std::string, std::string> metadata;
};

// All JSON access of the header is here, so that the reader can be swapped for another JSON
// reader without touching the validation: text -> entries and metadata, or a sentence.
std::optional<std::string> parse_header(std::string_view text, parsed_header& out) {
  using json = nlohmann::json;
  json h = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (h.is_discarded()) return std::string("the header is not well-formed JSON");
  if (!h.is_object()) return std::string("the header is not a JSON object");
  for (auto it = h.begin(); it != h.end(); ++it) {
    const std::string& key = it.key();
    const json& v = it.value();
    if (key == "__metadata__") {
      if (!v.is_object()) return std::string("'__metadata__' is not an object");
      for (auto m = v.begin(); m != v.end(); ++m) {
        if (!m.value().is_string()) return "metadata '" + m.key() + "' is not a string";
        out.metadata[m.key()] = m.value().get<std::string>();
      }
      continue;
    }
    header_entry e;
    e.name = key;
    if (!v.is_object()) return "tensor '" + key + "': the entry is not an object";
    auto dt = v.find("dtype");
    if (dt == v.end() || !dt->is_string()) return "tensor '" + key + "': no dtype string";
    e.dtype = dt->get<std::string>();
    auto sh = v.find("shape");
    if (sh == v.end() || !sh->is_array()) return "tensor '" + key + "': no shape array";
    for (const json& d : *sh) {
      if (!d.is_number_unsigned() || d.get<std::uint64_t>() > (1ull << 40))
        return "tensor '" + key + "': the shape holds something other than a non-negative integer";
      e.shape.push_back(static_cast<std::int64_t>(d.get<std::uint64_t>()));
    }
    auto off = v.find("data_offsets");
    if (off == v.end() || !off->is_array() || off->size() != 2 || !(*off)[0].is_number_unsigned() ||
        !(*off)[1].is_number_unsigned())
      return "tensor '" + key + "': data_offsets is not a pair of non-negative integers";
    e.begin = (*off)[0].get<std::uint64_t>();
    e.end = (*off)[1].get<std::uint64_t>();
    for (auto f = v.begin(); f != v.end(); ++f)
      if (f.key() != "dtype" && f.key() != "shape" && f.key() != "data_offsets")
        return "tensor '" + key + "': unknown field '" + f.key() + "'";
    out.entries.push_back(std::move(e));
  }
  return std::nullopt;
}

std::string header_json(const model_file& m, const std::vector<std::uint64_t>& offsets) {
  using json = nlohmann::ordered_json;
  json h = json::object();
  if (!m.metadata.empty()) {
    json md = json::object();
    for (const auto& [k, v] : m.metadata) md[k] = v;
    h["__metadata__"] = md;
  }
  for (std::size_t i = 0; i < m.tensors.size(); ++i) {
    const auto& t = m.tensors[i];
    h[t.name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {offsets[i], offsets[i + 1]}}};
  }
  return h.dump();
}

template <class T>
model_result<T> fail(std::string_view source, const std::string& why) {
  model_result<T> r;
  r.error = std::string(source) + ": " + why;
  return r;
}

}  // namespace

const model_tensor* model_file::find(std::string_view name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}
model_tensor* model_file::find(std::string_view name) {
  for (auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}
model_tensor& model_file::put(std::string name, std::vector<std::int64_t> shape, std::vector<float> values) {
  if (model_tensor* t = find(name)) {
    t->shape = std::move(shape);
    t->values = std::move(values);
    return *t;
  }
  tensors.push_back({std::move(name), std::move(shape), std::move(values)});
  return tensors.back();
}

std::string encode_model_file(const model_file& m) {
  std::vector<std::uint64_t> offsets{0};
  for (const auto& t : m.tensors) offsets.push_back(offsets.back() + t.values.size() * sizeof(float));
  std::string header = header_json(m, offsets);
  // The data starts 8-byte aligned, padded with spaces as safetensors does.
  while ((8 + header.size()) % 8 != 0) header.push_back(' ');
  std::string out;
  out.reserve(8 + header.size() + offsets.back());
  std::uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  out += header;
  for (const auto& t : m.tensors)
    out.append(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float));
  return out;
}

model_result<model_file> decode_model_file(std::string_view bytes, std::string_view source) {
  if (bytes.size() < 8) return fail<model_file>(source, "shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8)
    return fail<model_file>(source, "the header length (" + std::to_string(n) + " bytes) runs past the end of the file (" +
                                        std::to_string(bytes.size()) + " bytes)");
  if (n > max_header_bytes) return fail<model_file>(source, "the header is larger than 100 MB");
  parsed_header ph;
  if (auto e = parse_header(bytes.substr(8, n), ph)) return fail<model_file>(source, *e);
  std::string_view data = bytes.substr(8 + n);
  model_file m;
  m.metadata = std::move(ph.metadata);
  for (const auto& e : ph.entries) {
    if (e.dtype != "F32")
      return fail<model_file>(source, "tensor '" + e.name + "': dtype " + e.dtype + " is not supported (only F32)");
    if (e.begin > e.end || e.end > data.size())
      return fail<model_file>(source, "tensor '" + e.name + "': data_offsets [" + std::to_string(e.begin) + ", " +
                                          std::to_string(e.end) + "] lie outside the data (" +
                                          std::to_string(data.size()) + " bytes)");
    std::uint64_t count = 1;
    for (auto d : e.shape) {
      if (d != 0 && count > (std::numeric_limits<std::uint64_t>::max() / 8) / std::uint64_t(d))
        return fail<model_file>(source, "tensor '" + e.name + "': the shape is too large");
      count *= std::uint64_t(d);
    }
    if (e.end - e.begin != count * sizeof(float))
      return fail<model_file>(source, "tensor '" + e.name + "': data_offsets span " + std::to_string(e.end - e.begin) +
                                          " bytes but the shape needs " + std::to_string(count * sizeof(float)));
  }
  // No two tensors share bytes (sorted by start; empty tensors overlap nothing).
  std::vector<const header_entry*> by_start;
  for (const auto& e : ph.entries)
    if (e.end > e.begin) by_start.push_back(&e);
  std::sort(by_start.begin(), by_start.end(), [](auto* a, auto* b) { return a->begin < b->begin; });
  for (std::size_t i = 1; i < by_start.size(); ++i)
    if (by_start[i]->begin < by_start[i - 1]->end)
      return fail<model_file>(source, "tensor '" + by_start[i]->name + "': its data overlaps tensor '" +
                                          by_start[i - 1]->name + "'");
  for (const auto& e : ph.entries) {
    model_tensor t{e.name, e.shape, std::vector<float>((e.end - e.begin) / sizeof(float))};
    if (!t.values.empty()) std::memcpy(t.values.data(), data.data() + e.begin, e.end - e.begin);
    for (std::size_t i = 0; i < t.values.size(); ++i)
      if (!std::isfinite(t.values[i]))
        return fail<model_file>(source, "tensor '" + e.name + "': value " + std::to_string(i) + " is not finite");
    m.tensors.push_back(std::move(t));
  }
  model_result<model_file> r;
  r.value = std::move(m);
  return r;
}

model_result<model_file> read_model_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail<model_file>(path.string(), "cannot open the model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return fail<model_file>(path.string(), "cannot read the model file");
  std::string bytes = ss.str();
  return decode_model_file(bytes, path.string());
}

std::optional<std::string> write_model_file(const std::filesystem::path& path, const model_file& m) {
  for (const auto& t : m.tensors) {
    std::uint64_t count = 1;
    for (auto d : t.shape) count *= std::uint64_t(d);
    if (count != t.values.size())
      return path.string() + ": tensor '" + t.name + "' holds " + std::to_string(t.values.size()) +
             " values but its shape needs " + std::to_string(count);
  }
  return write_file_atomically(path, encode_model_file(m));
}

std::optional<std::string> metadata_string(const model_file& m, std::string_view key) {
  auto it = m.metadata.find(std::string(key));
  if (it == m.metadata.end()) return std::nullopt;
  return it->second;
}

std::optional<std::vector<std::string>> metadata_string_list(const model_file& m, std::string_view key) {
  auto s = metadata_string(m, key);
  if (!s) return std::nullopt;
  auto j = nlohmann::json::parse(*s, nullptr, false);
  if (j.is_discarded() || !j.is_array()) return std::nullopt;
  std::vector<std::string> out;
  for (const auto& v : j) {
    if (!v.is_string()) return std::nullopt;
    out.push_back(v.get<std::string>());
  }
  return out;
}

std::optional<std::vector<double>> metadata_number_list(const model_file& m, std::string_view key) {
  auto s = metadata_string(m, key);
  if (!s) return std::nullopt;
  auto j = nlohmann::json::parse(*s, nullptr, false);
  if (j.is_discarded() || !j.is_array()) return std::nullopt;
  std::vector<double> out;
  for (const auto& v : j) {
    if (!v.is_number()) return std::nullopt;
    out.push_back(v.get<double>());
    if (!std::isfinite(out.back())) return std::nullopt;
  }
  return out;
}

std::optional<double> metadata_number(const model_file& m, std::string_view key) {
  auto s = metadata_string(m, key);
  if (!s) return std::nullopt;
  auto j = nlohmann::json::parse(*s, nullptr, false);
  if (j.is_discarded() || !j.is_number()) return std::nullopt;
  double v = j.get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> metadata_integer(const model_file& m, std::string_view key, std::int64_t lo,
                                             std::int64_t hi) {
  auto s = metadata_string(m, key);
  if (!s) return std::nullopt;
  auto j = nlohmann::json::parse(*s, nullptr, false);
  if (j.is_discarded() || !j.is_number_integer()) return std::nullopt;
  std::int64_t v = j.get<std::int64_t>();
  if (v < lo || v > hi) return std::nullopt;
  return v;
}

std::string json_string_list(const std::vector<std::string>& v) { return nlohmann::json(v).dump(); }
std::string json_number_list(const std::vector<double>& v) { return nlohmann::json(v).dump(); }

}  // namespace maherp::runtime
