// The binary encoding of the runtime tables: one list of fields shared by the writer and the
// bounds-checked reader, a word-wise checksum, and the reader's checks of the log arrays.
#include "maherp/runtime/tables_binary.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <concepts>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "tables_detail.hpp"

namespace maherp::runtime {

static_assert(std::endian::native == std::endian::little,
              "the binary tables encoding is little-endian; this build's host is not");
static_assert(sizeof(int) == 4 && sizeof(double) == 8 && std::numeric_limits<double>::is_iec559,
              "the binary tables encoding needs 32-bit int and IEEE 754 double");

namespace {

using detail::bad_field;

// ---------------------------------------------------------------------------------------------
// The fields, in encoding order. `A` is the writer (with const tables) or the reader; every
// field goes through one of its members, so the two cannot disagree on the layout.
//
//   a.i32 / a.f64 / a.flag / a.enumeration / a.text   one scalar or string
//   a.packed(key, vector, max)                         u64 count, then the elements as they are
//   a.list(key, vector, max)                           u64 count, then fields(a, element) each
//   a.object(key, f)                                   f() with `key` added to the location

template <class S, class T>
concept is = std::same_as<std::remove_const_t<S>, T>;

template <class A, is<channel_table> C>
void fields(A& a, C& c) {
  a.text("name", c.name);
  a.text("unit", c.unit);
}

template <class A, is<stream_table> S>
void fields(A& a, S& s) {
  a.text("name", s.name);
  a.packed("labels", s.labels, tables_max_labels);
  a.packed("initial", s.initial, tables_max_labels);
  a.packed("transitions", s.transitions, tables_max_labels * (tables_max_labels + 1));
}

template <class A, is<pair_rule> R>
void fields(A& a, R& r) {
  a.i32("a", r.a);
  a.i32("b", r.b);
  a.u16("relations", r.relations);
  a.f64("confidence", r.confidence);
}

template <class A, is<level_table> L>
void fields(A& a, L& l) {
  a.i32("index", l.index);
  a.text("name", l.name);
  a.packed("labels", l.labels, tables_max_labels);
  a.list("composition", l.composition, tables_max_labels * tables_max_labels);
}

template <class A, is<duration_table> D>
void fields(A& a, D& d) {
  a.i32("min", d.min);
  a.i32("max", d.max);
  const auto n = static_cast<std::size_t>(tables_max_support);
  a.packed("pmf", d.pmf, n);
  a.packed("survival", d.survival, n);
  a.packed("hazard", d.hazard, n);
  a.packed("log_pmf", d.log_pmf, n);
  a.packed("log_survival", d.log_survival, n);
  a.packed("log_hazard", d.log_hazard, n);
}

template <class A, is<label_table> L>
void fields(A& a, L& l) {
  a.text("name", l.name);
  a.i32("level", l.level);
  a.i32("stream", l.stream);
  a.i32("composite", l.composite);
  a.object("duration", [&] { fields(a, l.duration); });
}

template <class A, is<slot_table> S>
void fields(A& a, S& s) {
  a.text("name", s.name);
  a.packed("labels", s.labels, tables_max_labels);
}

template <class A, is<composite_table> C>
void fields(A& a, C& c) {
  a.text("name", c.name);
  a.i32("level", c.level);
  a.i32("label", c.label);
  a.list("slots", c.slots, tables_max_slots);
  a.packed("relations", c.relations, tables_max_slots * tables_max_slots);
  a.flag("closed", c.closed);
  a.object("duration", [&] {
    a.i32("min", c.duration_min);
    a.i32("max", c.duration_max);
    a.enumeration("from", c.duration_source, 3);
  });
}

template <class A, is<predictor_table> P>
void fields(A& a, P& p) {
  a.enumeration("kind", p.kind, 2);
  a.text("path", p.path);
  a.text("written_path", p.written_path);
  a.packed("labels", p.labels, tables_max_labels);
  a.i32("window", p.window);
  a.i32("horizon", p.horizon);
}

template <class A, is<tables> T>
void fields(A& a, T& t) {
  a.text("task", t.task);
  a.f64("dt", t.dt);
  a.object("source", [&] {
    a.text("file", t.source_file);
    a.text("fnv1a64", t.source_hash);
  });
  a.object("observation", [&] { a.list("channels", t.channels, tables_max_labels); });
  a.list("streams", t.streams, tables_max_labels);
  a.list("levels", t.levels, tables_max_labels);
  a.list("labels", t.labels, tables_max_labels);
  a.object("admissible", [&] {
    a.packed("masks", t.admissible.masks, tables_max_labels * tables_max_labels);
    a.list("soft", t.admissible.soft, tables_max_labels * tables_max_labels);
  });
  a.list("composites", t.composites, tables_max_labels);
  a.list("predictors", t.predictors, tables_max_labels);
}

// ---------------------------------------------------------------------------------------------
// Writer

template <class T>
void append_raw(std::string& out, const T& v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

class writer {
 public:
  explicit writer(std::string& out) : out_(out) {}

  void i32(const char*, const int& v) { append_raw(out_, static_cast<std::int32_t>(v)); }
  void u16(const char*, const std::uint16_t& v) { append_raw(out_, v); }
  void f64(const char*, const double& v) { append_raw(out_, v); }
  void flag(const char*, const bool& v) { out_ += static_cast<char>(v ? 1 : 0); }
  template <class E>
  void enumeration(const char*, const E& v, int) {
    out_ += static_cast<char>(static_cast<std::uint8_t>(v));
  }
  void text(const char*, const std::string& s) {
    if (s.size() > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("a string of the tables is longer than 4 GiB");
    append_raw(out_, static_cast<std::uint32_t>(s.size()));
    out_ += s;
  }
  template <class T>
  void packed(const char*, const std::vector<T>& v, std::size_t) {
    append_raw(out_, static_cast<std::uint64_t>(v.size()));
    out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  template <class T>
  void list(const char*, const std::vector<T>& v, std::size_t) {
    append_raw(out_, static_cast<std::uint64_t>(v.size()));
    for (const auto& e : v) fields(*this, e);
  }
  template <class F>
  void object(const char*, F&& f) {
    f();
  }

 private:
  std::string& out_;
};

// The encoded size of a default element: fixed-width fields plus empty strings and vectors, the
// least that any element of type T takes. The reader checks counts against it before allocating.
template <class T>
std::size_t min_encoded_size() {
  static const std::size_t size = [] {
    std::string out;
    writer w(out);
    const T element{};
    fields(w, element);
    return out.size();
  }();
  return size;
}

// ---------------------------------------------------------------------------------------------
// Checksum: four lanes of a multiply-rotate round over little-endian u64 words, so that the
// lanes' multiplications overlap; then a final mix (docs/tables.md, "Checksum").

constexpr std::uint64_t prime1 = 0x9E3779B185EBCA87ull;
constexpr std::uint64_t prime2 = 0xC2B2AE3D27D4EB4Full;
constexpr std::uint64_t prime3 = 0x165667B19E3779F9ull;

inline std::uint64_t checksum_round(std::uint64_t lane, std::uint64_t word) {
  return std::rotl(lane + word * prime2, 31) * prime1;
}

inline std::uint64_t load_u64(const char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

// ---------------------------------------------------------------------------------------------
// Reader

// Strict UTF-8 (no overlong forms, no surrogates, at most U+10FFFF): the JSON form can carry
// only such strings, so tables read here can always be written as JSON.
bool valid_utf8(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const auto* end = p + s.size();
  while (p < end) {
    const unsigned c = *p;
    if (c < 0x80) {
      ++p;
      continue;
    }
    int extra = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      extra = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      extra = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      extra = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return false;
    }
    if (end - p <= extra) return false;
    if (p[1] < lo || p[1] > hi) return false;
    for (int k = 2; k <= extra; ++k)
      if (p[k] < 0x80 || p[k] > 0xBF) return false;
    p += extra + 1;
  }
  return true;
}

class reader {
 public:
  // `payload` starts at byte `offset` of a file of `file_size` bytes (for the messages).
  reader(std::string_view payload, std::size_t offset, std::size_t file_size)
      : data_(payload), offset_(offset), file_size_(file_size) {}

  void i32(const char* key, int& v) {
    std::int32_t x;
    raw(key, x);
    v = x;
  }
  void u16(const char* key, std::uint16_t& v) { raw(key, v); }
  void f64(const char* key, double& v) { raw(key, v); }
  void flag(const char* key, bool& v) {
    const std::size_t at = pos_;
    std::uint8_t b;
    raw(key, b);
    if (b > 1) fail(key, fmt::format("is {} at byte {}; a boolean is 0 or 1", b, offset_ + at));
    v = b == 1;
  }
  template <class E>
  void enumeration(const char* key, E& v, int count) {
    const std::size_t at = pos_;
    std::uint8_t b;
    raw(key, b);
    if (b >= count) {
      fail(key, fmt::format("value {} at byte {} is out of range (0 to {})", b, offset_ + at,
                            count - 1));
    }
    v = static_cast<E>(b);
  }
  void text(const char* key, std::string& s) {
    const std::size_t at = pos_;
    std::uint32_t n;
    raw(key, n);
    if (n > data_.size() - pos_) {
      fail(key,
           fmt::format("file ends inside this field: a string of {} bytes (length at byte {}), "
                       "{} bytes are left",
                       n, offset_ + at, data_.size() - pos_));
    }
    const std::string_view v = data_.substr(pos_, n);
    if (!valid_utf8(v)) fail(key, fmt::format("the string at byte {} is not UTF-8", offset_ + at));
    s.assign(v);
    pos_ += n;
  }
  template <class T>
  void packed(const char* key, std::vector<T>& v, std::size_t max_count) {
    const std::size_t n = count(key, max_count, sizeof(T));
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  template <class T>
  void list(const char* key, std::vector<T>& v, std::size_t max_count) {
    const std::size_t n = count(key, max_count, min_encoded_size<T>());
    v.resize(n);
    path_.push_back({key, 0});
    for (std::size_t i = 0; i < n; ++i) {
      path_.push_back({nullptr, i});
      fields(*this, v[i]);
      path_.pop_back();
    }
    path_.pop_back();
  }
  template <class F>
  void object(const char* key, F&& f) {
    path_.push_back({key, 0});
    f();
    path_.pop_back();
  }

  std::size_t position() const { return pos_; }

 private:
  struct segment {
    const char* key;  // nullptr for an array index
    std::size_t index;
  };

  std::string where(const char* key) const {
    std::string w;
    for (const auto& s : path_) {
      w += '/';
      w += s.key ? std::string(s.key) : std::to_string(s.index);
    }
    if (key) {
      w += '/';
      w += key;
    }
    return w;
  }
  [[noreturn]] void fail(const char* key, std::string why) const {
    throw bad_field{where(key), std::move(why)};
  }
  void need(const char* key, std::size_t n) const {
    if (n > data_.size() - pos_) {
      fail(key,
           fmt::format("file ends inside this field (byte {} of {})", offset_ + pos_, file_size_));
    }
  }
  template <class T>
  void raw(const char* key, T& v) {
    need(key, sizeof(T));
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
  }
  // A u64 count, checked against the limit and against what the remaining bytes can hold at
  // `element_size` bytes or more per element, before anything is allocated.
  std::size_t count(const char* key, std::size_t max_count, std::size_t element_size) {
    const std::size_t at = pos_;
    std::uint64_t n;
    raw(key, n);
    if (n > max_count)
      fail(key, fmt::format("has {} entries (count at byte {}); at most {} are supported", n,
                            offset_ + at, max_count));
    const std::size_t left = data_.size() - pos_;
    if (n > left / element_size) {
      fail(key, fmt::format("file ends inside this field: {} entries (count at byte {}) need at "
                            "least {} bytes, {} are left",
                            n, offset_ + at, n * element_size, left));
    }
    return static_cast<std::size_t>(n);
  }

  std::string_view data_;
  std::size_t offset_;
  std::size_t file_size_;
  std::size_t pos_ = 0;
  std::vector<segment> path_;
};

// ln p for p = m 2^e with m in [1, 2), from the concavity of ln on [1, 2]: above the chord,
// (m - 1) ln 2, and below the tangents at 1 and 2, m - 1 and ln 2 + (m - 2) / 2. The interval is
// at most 0.12 wide, so a stored log passes only within 0.12 of the true one (about 12 % in the
// probability); no std::log is needed, which keeps the check far cheaper than deriving the logs.
bool log_is_plausible(double p, double lp) {
  if (p == 0) return lp == -std::numeric_limits<double>::infinity();
  if (!std::isfinite(lp) || lp > 0) return false;
  constexpr double ln2 = 0.69314718055994530942;
  constexpr double slack = 1e-9;
  const auto bits = std::bit_cast<std::uint64_t>(p);
  const int biased = static_cast<int>((bits >> 52) & 0x7FF);
  double m;
  int e;
  if (biased == 0) {  // subnormal
    int k;
    const double f = std::frexp(p, &k);  // p = f 2^k, f in [0.5, 1)
    m = 2 * f;
    e = k - 1;
  } else {
    m = std::bit_cast<double>((bits & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
    e = biased - 1023;
  }
  const double base = e * ln2;
  const double lower = base + (m - 1) * ln2;
  const double upper = base + std::min(m - 1, ln2 + (m - 2) / 2);
  return lp >= lower - slack && lp <= upper + slack;
}

void check_logs(const std::vector<double>& values, const std::vector<double>& logs,
                const std::string& where, const char* name, const char* of) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (log_is_plausible(values[k], logs[k])) continue;
    const std::string w = fmt::format("{}/{}/{}", where, name, k);
    if (values[k] == 0)
      throw bad_field{
          w, fmt::format("is {}, but {} entry {} is 0: its log is -infinity", logs[k], of, k)};
    throw bad_field{w, fmt::format("is {:.17g}, but {} entry {} is {:.17g}, whose log is {:.17g}",
                                   logs[k], of, k, values[k], std::log(values[k]))};
  }
}

// What validate_tables does not check because the JSON form cannot express it: the stored logs,
// and -1 as the only "none" of a label's stream and composite.
void check_binary_only(const tables& t) {
  for (std::size_t i = 0; i < t.labels.size(); ++i) {
    const auto& l = t.labels[i];
    const std::string w = fmt::format("/labels/{}", i);
    if (l.stream < -1)
      throw bad_field{w + "/stream", fmt::format("is {}; -1 stands for no stream", l.stream)};
    if (l.composite < -1) {
      throw bad_field{w + "/composite",
                      fmt::format("is {}; -1 stands for no composite", l.composite)};
    }
    const auto& d = l.duration;
    const std::string dw = w + "/duration";
    check_logs(d.pmf, d.log_pmf, dw, "log_pmf", "the pmf");
    check_logs(d.survival, d.log_survival, dw, "log_survival", "the survival");
    check_logs(d.hazard, d.log_hazard, dw, "log_hazard", "the hazard");
  }
}

template <class T>
T header_field(std::string_view bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  return v;
}

}  // namespace

std::uint64_t tables_binary_checksum(std::string_view payload) {
  std::uint64_t v0 = prime1 + prime2, v1 = prime2, v2 = 0, v3 = 0 - prime1;
  const char* p = payload.data();
  const std::size_t n = payload.size();
  std::size_t k = 0;
  for (; k + 32 <= n; k += 32) {
    v0 = checksum_round(v0, load_u64(p + k));
    v1 = checksum_round(v1, load_u64(p + k + 8));
    v2 = checksum_round(v2, load_u64(p + k + 16));
    v3 = checksum_round(v3, load_u64(p + k + 24));
  }
  // The last words, the final one padded with zero bytes; word i goes to lane i mod 4.
  std::uint64_t* lanes[4] = {&v0, &v1, &v2, &v3};
  for (int lane = 0; k < n; k += 8, ++lane) {
    char word[8] = {};
    std::memcpy(word, p + k, std::min<std::size_t>(8, n - k));
    *lanes[lane] = checksum_round(*lanes[lane], load_u64(word));
  }
  std::uint64_t h = std::rotl(v0, 1) + std::rotl(v1, 7) + std::rotl(v2, 12) + std::rotl(v3, 18);
  h ^= static_cast<std::uint64_t>(n);
  h ^= h >> 33;
  h *= prime2;
  h ^= h >> 29;
  h *= prime3;
  h ^= h >> 32;
  return h;
}

bool is_tables_binary(std::string_view bytes) {
  return bytes.substr(0, tables_binary_magic.size()) == tables_binary_magic;
}

std::string write_tables_binary(const tables& t) {
  std::string out(tables_binary_header_size, '\0');
  writer w(out);
  fields(w, t);
  const std::string_view payload = std::string_view(out).substr(tables_binary_header_size);
  const std::uint64_t size = payload.size();
  const std::uint64_t sum = tables_binary_checksum(payload);
  const std::uint32_t version = tables_binary_version, flags = 0;
  std::memcpy(out.data(), tables_binary_magic.data(), 8);
  std::memcpy(out.data() + 8, &version, 4);
  std::memcpy(out.data() + 12, &flags, 4);
  std::memcpy(out.data() + 16, &size, 8);
  std::memcpy(out.data() + 24, &sum, 8);
  return out;
}

result<tables> load_tables_binary(std::string_view bytes) {
  auto fail = [](std::string location, std::string reason) {
    return result<tables>::fail(problem{std::move(location), std::move(reason)});
  };
  const std::size_t file_size = bytes.size();
  const std::size_t magic_bytes = std::min(file_size, tables_binary_magic.size());
  if (bytes.substr(0, magic_bytes) != tables_binary_magic.substr(0, magic_bytes) ||
      file_size == 0) {
    return fail("", "not a maherp binary tables file (it does not begin with \"MAHERPTB\")");
  }
  if (file_size < tables_binary_header_size) {
    return fail("", fmt::format("file ends inside the header ({} of its {} bytes)", file_size,
                                tables_binary_header_size));
  }
  const auto version = header_field<std::uint32_t>(bytes, 8);
  if (version != tables_binary_version) {
    return fail("", fmt::format("binary encoding version {} is not supported (this build "
                                "reads {})",
                                version, tables_binary_version));
  }
  const auto flags = header_field<std::uint32_t>(bytes, 12);
  if (flags != 0) {
    return fail(
        "", fmt::format("header flags are {:#x}; this build knows none (they must be 0)", flags));
  }
  const auto size = header_field<std::uint64_t>(bytes, 16);
  const std::size_t present = file_size - tables_binary_header_size;
  if (size > present) {
    return fail("", fmt::format("file ends inside the payload (byte {} of the {} that the "
                                "header announces)",
                                file_size, size + tables_binary_header_size));
  }
  if (size < present) {
    return fail("", fmt::format("{} trailing bytes after the payload (which ends at byte {})",
                                present - size, size + tables_binary_header_size));
  }
  const std::string_view payload = bytes.substr(tables_binary_header_size);
  if (tables_binary_checksum(payload) != header_field<std::uint64_t>(bytes, 24))
    return fail("", "checksum mismatch: the file is corrupted");

  try {
    tables t;
    reader in(payload, tables_binary_header_size, file_size);
    fields(in, t);
    if (in.position() != payload.size()) {
      return fail("", fmt::format("{} trailing bytes after the last field (byte {} of {})",
                                  payload.size() - in.position(),
                                  tables_binary_header_size + in.position(), file_size));
    }
    if (auto p = validate_tables(t)) return result<tables>::fail(std::move(*p));
    check_binary_only(t);
    return result<tables>::ok(std::move(t));
  } catch (const bad_field& b) {
    return fail(b.where, b.why);
  } catch (const std::bad_alloc&) {
    return fail("", "the tables do not fit in memory");
  }
}

}  // namespace maherp::runtime
