// Reader, validator and writer of the `maherp.intervals` version 1 file.
#include "maherp/runtime/intervals.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "maherp/runtime/detail/json_reader.hpp"
#include "maherp/runtime/read_file.hpp"

namespace maherp::runtime {
namespace {

using json = nlohmann::json;
using detail::json_object;
using detail::problem_sink;
using detail::type_phrase;

std::string child(const std::string& at, std::string_view key) {
  return detail::pointer_child(at, key);
}
std::string child(const std::string& at, std::size_t index) {
  return detail::pointer_child(at, index);
}

// Structural reading of the parsed document into the structs; semantic rules come after. Each
// object kind has its own function, so that a new version adds fields in one place.
class reader {
 public:
  explicit reader(problem_sink& sink) : sink_(sink) {}

  std::optional<intervals_file> read(const json& root) {
    json_object doc(root, "", sink_,
                    {"format", "version", "task", "dt", "labels", "tracks", "beliefs"},
                    detail::extensions::ignored, "a JSON object");
    if (!doc.ok()) return std::nullopt;
    const json* format = doc.required("format");
    if (!format) return std::nullopt;
    if (!format->is_string() || format->get<std::string>() != intervals_format_name) {
      sink_.add("/format", fmt::format("expected \"{}\", found {}", intervals_format_name,
                                       detail::show_value(*format)));
      return std::nullopt;  // another kind of file: the rest would only be noise
    }
    const json* version = doc.required("version");
    if (!version) return std::nullopt;
    if (!version->is_number_integer() ||
        (version->get<std::int64_t>() != intervals_format_version &&
         version->get<std::int64_t>() != intervals_format_version_2)) {
      sink_.add("/version", fmt::format("unsupported version {}: this maherp reads versions {} and {}",
                                        detail::show_value(*version), intervals_format_version,
                                        intervals_format_version_2));
      return std::nullopt;
    }
    version_ = static_cast<int>(version->get<std::int64_t>());

    intervals_file file;
    if (auto task = doc.string("task")) file.task = std::move(*task);
    if (auto dt = doc.number("dt")) file.dt = *dt;
    if (doc.has("labels")) {
      if (auto names = doc.strings("labels")) file.labels = std::move(*names);
    }
    if (const json* tracks = doc.array("tracks", "an array of tracks")) {
      for (std::size_t i = 0; i < tracks->size() && !sink_.full(); ++i) {
        file.tracks.push_back(read_track((*tracks)[i], child("/tracks", i)));
      }
    }
    if (const json* b = doc.optional("beliefs")) {
      if (b->is_object()) {
        file.belief_sets.push_back(read_beliefs(*b, "/beliefs"));
      } else if (b->is_array()) {
        for (std::size_t i = 0; i < b->size() && !sink_.full(); ++i) {
          file.belief_sets.push_back(read_beliefs((*b)[i], child("/beliefs", i)));
        }
      } else {
        sink_.add("/beliefs", fmt::format("must be a beliefs object (or an array of them), not {}",
                                          type_phrase(*b)));
      }
    }
    return file;
  }

 private:
  track read_track(const json& v, const std::string& at) {
    track t;
    json_object o(v, at, sink_, {"name", "intervals"}, detail::extensions::ignored,
                  "a track object");
    if (!o.ok()) return t;
    if (auto name = o.string("name")) t.name = std::move(*name);
    if (const json* list = o.array("intervals", "an array of intervals")) {
      t.intervals.reserve(list->size());
      for (std::size_t i = 0; i < list->size() && !sink_.full(); ++i) {
        t.intervals.push_back(read_interval((*list)[i], child(o.at("intervals"), i)));
      }
    }
    return t;
  }

  interval read_interval(const json& v, const std::string& at) {
    interval iv;
    json_object o(v, at, sink_, {"label", "level", "stream", "start", "end", "confidence"},
                  detail::extensions::ignored, "an interval object");
    if (!o.ok()) return iv;
    if (auto label = o.string("label")) iv.label = std::move(*label);
    if (auto level = o.integer("level", 0, intervals_max_level))
      iv.level = static_cast<int>(*level);
    if (auto stream = o.string_or_null("stream")) iv.stream = std::move(*stream);
    if (auto start = o.integer("start", 0, intervals_max_sample)) iv.start = *start;
    if (auto end = o.integer("end", 0, intervals_max_sample)) iv.end = *end;
    if (auto c = o.number_or("confidence", 1.0)) iv.confidence = *c;
    return iv;
  }

  beliefs read_beliefs(const json& v, const std::string& at) {
    beliefs b;
    json_object o(v, at, sink_, {"track", "stream", "level", "labels", "start", "values"},
                  detail::extensions::ignored, "a beliefs object");
    if (!o.ok()) return b;
    if (auto t = o.string("track")) b.track = std::move(*t);
    if (auto stream = o.string_or_null("stream")) b.stream = std::move(*stream);
    if (o.has("level")) {
      if (version_ < intervals_format_version_2) {
        sink_.add(o.at("level"), "a beliefs block with a level needs version 2");
      } else if (auto h = o.integer("level", 1, 1000)) {
        b.level = static_cast<int>(*h);
        if (b.stream) sink_.add(at, "a beliefs block has a stream or a level, not both");
      }
    }
    auto labels = o.strings("labels");
    if (labels) b.labels = std::move(*labels);
    if (auto start = o.integer("start", 0, intervals_max_sample)) b.start = *start;
    const json* values = o.array("values", "an array of rows");
    if (!values || !labels) return b;
    read_rows(*values, o.at("values"), b);
    return b;
  }

  // The rows of a beliefs block: one probability per label each.
  void read_rows(const json& values, const std::string& values_at, beliefs& b) {
    const std::size_t columns = b.labels.size();
    b.values.reserve(values.size() * columns);
    for (std::size_t r = 0; r < values.size() && !sink_.full(); ++r) {
      const json& row = values[r];
      std::string row_at = child(values_at, r);
      if (!row.is_array()) {
        sink_.add(row_at, fmt::format("must be an array of {} probabilities, not {}", columns,
                                      type_phrase(row)));
        b.values.insert(b.values.end(), columns, 0.0);
        continue;
      }
      if (row.size() != columns) {
        sink_.add(row_at,
                  fmt::format("has {} values but there are {} labels", row.size(), columns));
        b.values.insert(b.values.end(), columns, 0.0);
        continue;
      }
      for (std::size_t c = 0; c < columns; ++c) {
        auto x = detail::read_number(row[c], child(row_at, c), sink_);
        b.values.push_back(x ? *x : 0.0);
      }
    }
  }

  problem_sink& sink_;
  int version_ = intervals_format_version;
};

void validate_into(const intervals_file& file, problem_sink& sink) {
  if (file.task.empty()) sink.add("/task", "must not be empty");
  if (!std::isfinite(file.dt) || file.dt <= 0) {
    sink.add("/dt", fmt::format("must be a positive number of seconds, not {}", file.dt));
  }
  std::unordered_set<std::string> model_labels;
  if (file.labels) {
    for (std::size_t i = 0; i < file.labels->size(); ++i) {
      const auto& name = (*file.labels)[i];
      if (name.empty()) sink.add(child("/labels", i), "a label name must not be empty");
      if (!model_labels.insert(name).second) {
        sink.add(child("/labels", i), fmt::format("label '{}' is listed twice", name));
      }
    }
  }
  auto check_known_label = [&](const std::string& name, const std::string& at) {
    if (file.labels && !name.empty() && !model_labels.contains(name)) {
      sink.add(at, fmt::format("label '{}' is not in the file's \"labels\" list", name));
    }
  };

  std::unordered_map<std::string, std::size_t> track_index;
  for (std::size_t t = 0; t < file.tracks.size() && !sink.full(); ++t) {
    const track& tr = file.tracks[t];
    std::string at = child("/tracks", t);
    if (tr.name.empty()) sink.add(child(at, "name"), "a track name must not be empty");
    if (!track_index.emplace(tr.name, t).second) {
      sink.add(child(at, "name"), fmt::format("track '{}' appears twice", tr.name));
    }
    for (std::size_t i = 0; i < tr.intervals.size() && !sink.full(); ++i) {
      const interval& iv = tr.intervals[i];
      std::string iat = child(child(at, "intervals"), i);
      if (iv.label.empty()) sink.add(child(iat, "label"), "a label name must not be empty");
      check_known_label(iv.label, child(iat, "label"));
      if (iv.level < 0) sink.add(child(iat, "level"), "must be non-negative");
      if (iv.stream && iv.stream->empty()) {
        sink.add(child(iat, "stream"), "a stream name must not be empty (use null for none)");
      }
      if (iv.start < 0 || iv.start > intervals_max_sample) {
        sink.add(child(iat, "start"),
                 fmt::format("{} is out of range [0, {}]", iv.start, intervals_max_sample));
      }
      if (iv.end < 0 || iv.end > intervals_max_sample) {
        sink.add(child(iat, "end"),
                 fmt::format("{} is out of range [0, {}]", iv.end, intervals_max_sample));
      }
      if (iv.end <= iv.start) {
        sink.add(child(iat, "end"),
                 fmt::format("end ({}) must be greater than start ({}): intervals are half-open "
                             "[start, end) and not empty",
                             iv.end, iv.start));
      }
      if (!(iv.confidence >= 0.0 && iv.confidence <= 1.0)) {
        sink.add(child(iat, "confidence"), fmt::format("{} is outside [0, 1]", iv.confidence));
      }
    }
  }

  std::set<std::tuple<std::string, std::optional<std::string>, std::optional<int>>> belief_keys;
  for (std::size_t k = 0; k < file.belief_sets.size() && !sink.full(); ++k) {
    const beliefs& b = file.belief_sets[k];
    std::string at = file.belief_sets.size() == 1 ? std::string("/beliefs") : child("/beliefs", k);
    auto tr = track_index.find(b.track);
    if (tr == track_index.end()) {
      sink.add(child(at, "track"), fmt::format("no track named '{}'", b.track));
    }
    if (b.stream && b.stream->empty()) {
      sink.add(child(at, "stream"), "a stream name must not be empty (use null for none)");
    }
    if (!belief_keys.emplace(b.track, b.stream, b.level).second) {
      sink.add(at, fmt::format("a second beliefs entry for track '{}'{}", b.track,
                               b.stream  ? " and stream '" + *b.stream + "'"
                               : b.level ? fmt::format(" and level {}", *b.level)
                                         : std::string()));
    }
    const std::string_view reserved = b.level ? beliefs_none_column : beliefs_ended_column;
    if (b.labels.empty()) sink.add(child(at, "labels"), "must name at least one label");
    std::unordered_map<std::string, std::size_t> columns;
    for (std::size_t c = 0; c < b.labels.size(); ++c) {
      std::string lat = child(child(at, "labels"), c);
      if (b.labels[c].empty()) sink.add(lat, "a label name must not be empty");
      if (!columns.emplace(b.labels[c], c).second) {
        sink.add(lat, fmt::format("label '{}' is listed twice", b.labels[c]));
      }
      if (b.labels[c] != reserved) check_known_label(b.labels[c], lat);
    }
    // Every label that the track shows on the believed stream(s) (level 0) or level needs a
    // column.
    if (tr != track_index.end()) {
      const track& t = file.tracks[tr->second];
      std::set<std::string> missing;
      for (const auto& iv : t.intervals) {
        if (iv.level != b.level.value_or(0)) continue;
        if (b.stream && iv.stream != b.stream) continue;
        if (!iv.label.empty() && !columns.contains(iv.label)) missing.insert(iv.label);
      }
      for (const auto& m : missing) {
        sink.add(child(at, "labels"),
                 fmt::format("level-{} label '{}' of track '{}' has no column in the beliefs",
                             b.level.value_or(0), m, b.track));
      }
    }
    if (b.start < 0 || b.start > intervals_max_sample) {
      sink.add(child(at, "start"),
               fmt::format("{} is out of range [0, {}]", b.start, intervals_max_sample));
    }
    if (b.labels.empty()) continue;
    if (b.values.size() % b.labels.size() != 0) {
      sink.add(child(at, "values"), fmt::format("{} numbers do not make whole rows of {}",
                                                b.values.size(), b.labels.size()));
      continue;
    }
    const std::size_t rows = b.rows();
    if (rows == 0) sink.add(child(at, "values"), "must hold at least one row");
    if (b.start + static_cast<std::int64_t>(rows) > intervals_max_sample) {
      sink.add(child(at, "values"), "the rows run past the largest sample index");
    }
    // A row's location is spelled out only for a problem (the rows may number millions).
    const std::string values_at = child(at, "values");
    for (std::size_t r = 0; r < rows && !sink.full(); ++r) {
      const auto row_at = [&values_at, r] { return child(values_at, r); };
      double sum = 0.0;
      bool row_ok = true;
      for (std::size_t c = 0; c < b.labels.size(); ++c) {
        double x = b.at(r, c);
        if (!(x >= 0.0 && x <= 1.0)) {
          sink.add(child(row_at(), c), fmt::format("{} is not a probability in [0, 1]", x));
          row_ok = false;
        }
        sum += x;
      }
      if (row_ok && !(std::abs(sum - 1.0) <= beliefs_row_sum_tolerance)) {
        sink.add(row_at(), fmt::format("the row sums to {:.6g}, not 1 (tolerance {})", sum,
                                     beliefs_row_sum_tolerance));
      }
    }
  }
}

// Numbers and strings exactly as nlohmann prints them: shortest round-trip doubles, escaped
// strings; invalid UTF-8 is replaced rather than thrown on.
std::string dump(const json& v) {
  return v.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string dump_stream(const std::optional<std::string>& s) {
  return s ? dump(json(*s)) : std::string("null");
}

// A double appended as dump(json(x)) writes it (Grisu2 through nlohmann's own to_chars, "null"
// when not finite), without building a json value and a string per number: the belief blocks
// hold millions of them.
// Writes at p (at least 32 bytes free); returns the end.
char* write_number(char* p, double x) {
  const auto put = [p](const char* text, std::size_t n) {
    std::memcpy(p, text, n);
    return p + n;
  };
  if (!std::isfinite(x)) return put("null", 4);
  if (x == 0 && !std::signbit(x)) return put("0.0", 3);
  if (x == 1) return put("1.0", 3);
  return nlohmann::detail::to_chars(p, p + 32, x);
}

}  // namespace

result<intervals_file> parse_intervals(std::string_view json_text) {
  problem_sink sink(intervals_max_problems);
  std::optional<json> root = detail::parse_json(json_text, sink);
  if (!root) return result<intervals_file>::fail(sink.take());
  reader r(sink);
  std::optional<intervals_file> file = r.read(*root);
  // The semantic rules run only when every value was read: a missing "end" read as 0 would
  // otherwise also be reported as "end must be greater than start".
  if (file && sink.values_sound()) validate_into(*file, sink);
  if (!sink.empty() || !file) return result<intervals_file>::fail(sink.take());
  return result<intervals_file>::ok(std::move(*file));
}

result<intervals_file> read_intervals_file(const std::filesystem::path& path) {
  result<std::string> text = read_file(path);
  if (!text) return result<intervals_file>::fail(text);
  return parse_intervals(*text);
}

std::vector<problem> validate_intervals(const intervals_file& file) {
  problem_sink sink(intervals_max_problems);
  validate_into(file, sink);
  return sink.take();
}

std::string write_intervals(const intervals_file& file) {
  std::string out;
  out += "{\n";
  out += fmt::format("  \"format\": {},\n", dump(json(intervals_format_name)));
  bool blocks = file.belief_sets.size() > 1;
  for (const auto& b : file.belief_sets) blocks = blocks || b.level.has_value();
  out += fmt::format("  \"version\": {},\n",
                     blocks ? intervals_format_version_2 : intervals_format_version);
  out += fmt::format("  \"task\": {},\n", dump(json(file.task)));
  out += fmt::format("  \"dt\": {},\n", dump(json(file.dt)));
  if (file.labels) out += fmt::format("  \"labels\": {},\n", dump(json(*file.labels)));
  out += "  \"tracks\": [";
  for (std::size_t t = 0; t < file.tracks.size(); ++t) {
    const track& tr = file.tracks[t];
    out += t ? ",\n" : "\n";
    out += fmt::format("    {{\n      \"name\": {},\n      \"intervals\": [", dump(json(tr.name)));
    for (std::size_t i = 0; i < tr.intervals.size(); ++i) {
      const interval& iv = tr.intervals[i];
      out += i ? ",\n" : "\n";
      out += fmt::format(
          "        {{\"label\": {}, \"level\": {}, \"stream\": {}, \"start\": {}, \"end\": {}, "
          "\"confidence\": {}}}",
          dump(json(iv.label)), iv.level, dump_stream(iv.stream), iv.start, iv.end,
          dump(json(iv.confidence)));
    }
    out += tr.intervals.empty() ? "]\n    }" : "\n      ]\n    }";
  }
  out += file.tracks.empty() ? "]" : "\n  ]";
  // `first` is what goes before the opening brace: the object sits on the "beliefs" line itself
  // when there is one, and on its own indented line inside an array.
  auto write_beliefs = [&out](const beliefs& b, const std::string& indent,
                              const std::string& first) {
    out += first + "{\n";
    out += fmt::format("{}  \"track\": {},\n", indent, dump(json(b.track)));
    if (b.stream) out += fmt::format("{}  \"stream\": {},\n", indent, dump(json(*b.stream)));
    if (b.level) out += fmt::format("{}  \"level\": {},\n", indent, *b.level);
    out += fmt::format("{}  \"labels\": {},\n", indent, dump(json(b.labels)));
    out += fmt::format("{}  \"start\": {},\n", indent, b.start);
    out += indent + "  \"values\": [";
    const std::size_t rows = b.rows();
    const std::string row_open = indent + "    [";
    // At most 24 bytes a number ("-2.2250738585072014e-308") and 2 for its separator.
    std::vector<char> line(row_open.size() + 8 + b.labels.size() * 26 + 32);
    for (std::size_t r = 0; r < rows; ++r) {
      // The row is formatted in `line`, then appended at once.
      char* p = line.data();
      if (r) *p++ = ',';
      *p++ = '\n';
      p = std::copy(row_open.begin(), row_open.end(), p);
      for (std::size_t c = 0; c < b.labels.size(); ++c) {
        if (c) {
          *p++ = ',';
          *p++ = ' ';
        }
        p = write_number(p, b.at(r, c));
      }
      *p++ = ']';
      out.append(line.data(), static_cast<std::size_t>(p - line.data()));
    }
    out += rows ? "\n" + indent + "  ]\n" : "]\n";
    out += indent + "}";
  };
  // At most 26 bytes a number and its separator, reserved at once (pages never written to are
  // not touched): the belief rows are then appended without reallocating.
  std::size_t reserve = out.size() + 64;
  for (const auto& b : file.belief_sets) reserve += 256 + b.rows() * (b.labels.size() * 26 + 16);
  out.reserve(reserve);
  if (file.belief_sets.size() == 1) {
    write_beliefs(file.belief_sets[0], "  ", ",\n  \"beliefs\": ");
  } else if (file.belief_sets.size() > 1) {
    out += ",\n  \"beliefs\": [";
    for (std::size_t k = 0; k < file.belief_sets.size(); ++k) {
      write_beliefs(file.belief_sets[k], "    ", k ? ",\n    " : "\n    ");
    }
    out += "\n  ]";
  }
  out += "\n}\n";
  return out;
}

std::vector<std::string> label_order(const intervals_file& file) {
  if (file.labels) return *file.labels;
  std::vector<std::string> order;
  std::unordered_set<std::string> seen;
  auto add = [&](const std::string& name) {
    if (seen.insert(name).second) order.push_back(name);
  };
  for (const auto& t : file.tracks) {
    for (const auto& iv : t.intervals) add(iv.label);
  }
  for (const auto& b : file.belief_sets) {
    for (const auto& l : b.labels) add(l);
  }
  return order;
}

}  // namespace maherp::runtime
