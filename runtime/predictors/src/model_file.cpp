// Safetensors-layout model files: validating decoder and encoder (docs/models.md).
#include "maherp/runtime/model_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/detail/json_reader.hpp"

namespace maherp::runtime {

namespace {

static_assert(std::endian::native == std::endian::little, "model files are little-endian");

// Headers above this are refused before parsing (safetensors' own limit is 100 MB).
constexpr std::uint64_t max_header_bytes = 100u << 20;

// One tensor entry of the header, checked against the data's size but before its data is read.
struct header_entry {
  std::string name;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
  std::string at;  // the entry's JSON pointer in the header, for the overlap message
};

struct parsed_header {
  std::vector<header_entry> entries;  // in the header's order (the JSON object's key order)
  std::map<std::string, std::string> metadata;
};

using detail::json;
using detail::json_object;
using detail::pointer_child;
using detail::problem_sink;

// Reference token back to the key it names ("~1" is '/', "~0" is '~').
std::string unescape_token(std::string_view token) {
  std::string out;
  for (std::size_t i = 0; i < token.size(); ++i) {
    if (token[i] == '~' && i + 1 < token.size()) {
      out += token[i + 1] == '1' ? '/' : '~';
      ++i;
    } else {
      out += token[i];
    }
  }
  return out;
}

// The first `n` reference tokens of a pointer ("/w/shape/1" -> "w", "shape"), unescaped.
std::vector<std::string> leading_keys(std::string_view at, std::size_t n) {
  std::vector<std::string> keys;
  std::size_t pos = 0;
  while (keys.size() < n && pos < at.size() && at[pos] == '/') {
    std::size_t next = at.find('/', pos + 1);
    keys.push_back(unescape_token(at.substr(
        pos + 1, next == std::string_view::npos ? std::string_view::npos : next - pos - 1)));
    pos = next == std::string_view::npos ? at.size() : next;
  }
  return keys;
}

// One line of the loader's message: the file, what the problem is in (a tensor, a metadata key or
// the header), its JSON pointer in the header, and the reason.
std::string problem_line(std::string_view source, const problem& p) {
  if (p.location.empty()) return fmt::format("{}: header: {}", source, p.reason);
  auto keys = leading_keys(p.location, 2);
  if (keys.empty()) return fmt::format("{}: header at {}: {}", source, p.location, p.reason);
  if (keys[0] != "__metadata__")
    return fmt::format("{}: tensor '{}' at {}: {}", source, keys[0], p.location, p.reason);
  if (keys.size() == 2)
    return fmt::format("{}: metadata '{}' at {}: {}", source, keys[1], p.location, p.reason);
  return fmt::format("{}: header at {}: {}", source, p.location, p.reason);
}

// Reads one tensor entry: exactly dtype, shape and data_offsets, checked against the data's size.
void parse_entry(const std::string& name, const json& v, std::uint64_t data_bytes,
                 parsed_header& out, problem_sink& sink) {
  header_entry e;
  e.name = name;
  e.at = pointer_child("", name);
  json_object entry(v, e.at, sink, {"dtype", "shape", "data_offsets"}, detail::extensions::rejected,
                    "an object with dtype, shape and data_offsets");
  if (!entry.ok()) return;
  bool ok = true;
  if (auto dtype = entry.string("dtype")) {
    if (*dtype != "F32") {
      sink.add(entry.at("dtype"), fmt::format("dtype {} is not supported (only F32)", *dtype));
      ok = false;
    }
  } else {
    ok = false;
  }
  // 2^40 per dimension keeps the product check below from overflowing on any single factor.
  std::uint64_t count = 1;
  if (auto shape = entry.integers("shape", 0, std::int64_t(1) << 40)) {
    for (auto d : *shape) {
      if (d != 0 && count > (std::numeric_limits<std::uint64_t>::max() / 8) / std::uint64_t(d)) {
        sink.add(entry.at("shape"), "the shape is too large");
        ok = false;
        break;
      }
      count *= std::uint64_t(d);
    }
    e.shape = std::move(*shape);
  } else {
    ok = false;
  }
  const std::string off_at = entry.at("data_offsets");
  if (const json* off = entry.array("data_offsets", "a pair [begin, end] of byte offsets")) {
    if (off->size() != 2) {
      sink.add(off_at, fmt::format("must be a pair [begin, end] of byte offsets, not {} values",
                                   off->size()));
      ok = false;
    } else {
      auto begin = detail::read_integer((*off)[0], pointer_child(off_at, 0), sink, 0,
                                        std::numeric_limits<std::int64_t>::max());
      auto end = detail::read_integer((*off)[1], pointer_child(off_at, 1), sink, 0,
                                      std::numeric_limits<std::int64_t>::max());
      if (begin && end) {
        e.begin = std::uint64_t(*begin);
        e.end = std::uint64_t(*end);
        if (e.begin > e.end || e.end > data_bytes) {
          sink.add(off_at, fmt::format("data_offsets [{}, {}] lie outside the data ({} bytes)",
                                       e.begin, e.end, data_bytes));
          ok = false;
        } else if (ok && e.end - e.begin != count * sizeof(float)) {
          sink.add(off_at, fmt::format("data_offsets span {} bytes but the shape needs {}",
                                       e.end - e.begin, count * sizeof(float)));
          ok = false;
        }
      } else {
        ok = false;
      }
    }
  } else {
    ok = false;
  }
  if (ok) out.entries.push_back(std::move(e));
}

// All JSON access of the header is here, through the shared reader: text -> entries and metadata,
// every problem in `sink` at its JSON pointer (a key given twice, at any depth, is one of them).
void parse_header(std::string_view text, std::uint64_t data_bytes, parsed_header& out,
                  problem_sink& sink) {
  std::optional<json> root = detail::parse_json(text, sink);
  if (!root) return;
  if (!detail::read_object(*root, "", sink, "an object of tensors")) return;
  // Top-level keys are tensor names (an open set) plus "__metadata__".
  for (auto it = root->begin(); it != root->end() && !sink.full(); ++it) {
    const std::string& key = it.key();
    if (key != "__metadata__") {
      parse_entry(key, it.value(), data_bytes, out, sink);
      continue;
    }
    const std::string md_at = pointer_child("", key);
    if (!detail::read_object(it.value(), md_at, sink, "an object of strings")) continue;
    for (auto m = it.value().begin(); m != it.value().end(); ++m)
      if (auto s = detail::read_string(m.value(), pointer_child(md_at, m.key()), sink))
        out.metadata[m.key()] = *s;
  }
  // No two tensors share bytes (sorted by start; empty tensors overlap nothing).
  std::vector<const header_entry*> by_start;
  for (const auto& e : out.entries)
    if (e.end > e.begin) by_start.push_back(&e);
  std::sort(by_start.begin(), by_start.end(), [](auto* a, auto* b) { return a->begin < b->begin; });
  for (std::size_t i = 1; i < by_start.size(); ++i)
    if (by_start[i]->begin < by_start[i - 1]->end)
      sink.add(pointer_child(by_start[i]->at, "data_offsets"),
               fmt::format("its data overlaps tensor '{}'", by_start[i - 1]->name));
}

std::string header_json(const model_file& m, const std::vector<std::uint64_t>& offsets) {
  // The writer keeps the tensors' order (the reader's json sorts keys).
  using ordered = nlohmann::ordered_json;
  ordered h = ordered::object();
  if (!m.metadata.empty()) {
    ordered md = ordered::object();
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
result<T> fail(std::string_view source, const std::string& why) {
  return result<T>::fail(std::string(source) + ": " + why);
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

result<model_file> decode_model_file(std::string_view bytes, std::string_view source) {
  if (bytes.size() < 8) return fail<model_file>(source, "shorter than the 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= std::uint64_t(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8)
    return fail<model_file>(source, "the header length (" + std::to_string(n) + " bytes) runs past the end of the file (" +
                                        std::to_string(bytes.size()) + " bytes)");
  if (n > max_header_bytes) return fail<model_file>(source, "the header is larger than 100 MB");
  std::string_view data = bytes.substr(8 + n);
  parsed_header ph;
  problem_sink sink;
  parse_header(bytes.substr(8, n), data.size(), ph, sink);
  if (!sink.empty()) {
    // One line per problem, each naming the file and where in the header it is.
    std::vector<problem> lines;
    for (const auto& p : sink.problems()) lines.push_back(problem{{}, problem_line(source, p)});
    return result<model_file>::fail(std::move(lines));
  }
  model_file m;
  m.metadata = std::move(ph.metadata);
  for (const auto& e : ph.entries) {
    model_tensor t{e.name, e.shape, std::vector<float>((e.end - e.begin) / sizeof(float))};
    if (!t.values.empty()) std::memcpy(t.values.data(), data.data() + e.begin, e.end - e.begin);
    for (std::size_t i = 0; i < t.values.size(); ++i)
      if (!std::isfinite(t.values[i]))
        return fail<model_file>(source, "tensor '" + e.name + "': value " + std::to_string(i) + " is not finite");
    m.tensors.push_back(std::move(t));
  }
  return result<model_file>::ok(std::move(m));
}

result<model_file> read_model_file(const std::filesystem::path& path) {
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

namespace {

// A metadata value parsed as JSON text by the shared reader, then read by `read` (one of its
// typed getters); nullopt when the key is missing or the text or the value is bad (the helpers
// answer yes or no: the architecture's checks word the message).
template <class Read>
auto metadata_json(const model_file& m, std::string_view key, Read read)
    -> decltype(read(json(), std::declval<problem_sink&>())) {
  auto s = metadata_string(m, key);
  if (!s) return std::nullopt;
  problem_sink sink;
  std::optional<json> j = detail::parse_json(*s, sink);
  if (!j || !sink.empty()) return std::nullopt;
  auto v = read(*j, sink);
  if (!sink.empty()) return std::nullopt;
  return v;
}

}  // namespace

std::optional<std::vector<std::string>> metadata_string_list(const model_file& m,
                                                             std::string_view key) {
  return metadata_json(
      m, key, [](const json& j, problem_sink& sink) { return detail::read_strings(j, "", sink); });
}

std::optional<std::vector<double>> metadata_number_list(const model_file& m, std::string_view key) {
  return metadata_json(
      m, key, [](const json& j, problem_sink& sink) { return detail::read_numbers(j, "", sink); });
}

std::optional<double> metadata_number(const model_file& m, std::string_view key) {
  return metadata_json(
      m, key, [](const json& j, problem_sink& sink) { return detail::read_number(j, "", sink); });
}

std::optional<std::int64_t> metadata_integer(const model_file& m, std::string_view key, std::int64_t lo,
                                             std::int64_t hi) {
  return metadata_json(m, key, [lo, hi](const json& j, problem_sink& sink) {
    return detail::read_integer(j, "", sink, lo, hi);
  });
}

std::string json_string_list(const std::vector<std::string>& v) { return nlohmann::json(v).dump(); }
std::string json_number_list(const std::vector<double>& v) { return nlohmann::json(v).dump(); }

}  // namespace maherp::runtime
