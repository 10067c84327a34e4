// Reader, validator and writer of the `maherp.intervals` version 1 file.
#include "maherp/runtime/intervals.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace maherp::runtime {
namespace {

using json = nlohmann::json;

// JSON pointer escaping (RFC 6901): '~' → "~0", '/' → "~1".
std::string pointer_token(std::string_view key) {
  std::string out;
  out.reserve(key.size());
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string child(const std::string& at, std::string_view key) {
  return at + "/" + pointer_token(key);
}
std::string child(const std::string& at, std::size_t index) {
  return at + "/" + std::to_string(index);
}

// A value as it appears in a message: short, one line.
std::string show(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 40) s = s.substr(0, 37) + "...";
  return s;
}

std::string type_name(const json& v) {
  if (v.is_number_integer()) return "integer";
  if (v.is_number_float()) return "number";
  return v.type_name();
}

// Collects problems up to the cap; past it, records one last "stopped" note and ignores the rest.
class problem_sink {
 public:
  void add(std::string location, std::string reason) {
    if (problems_.size() < intervals_max_problems) {
      problems_.push_back({std::move(location), std::move(reason)});
    } else if (!truncated_) {
      truncated_ = true;
      problems_.push_back(
          {"", fmt::format("too many problems; stopped after {}", intervals_max_problems)});
    }
  }
  // A problem that leaves every value readable (an unknown field, a duplicate key): the semantic
  // rules can still run after it.
  void add_soft(std::string location, std::string reason) {
    ++soft_;
    add(std::move(location), std::move(reason));
  }
  bool full() const { return truncated_; }
  bool empty() const { return problems_.empty(); }
  // Only soft problems so far: every field was read with its type.
  bool values_sound() const { return problems_.size() == soft_ && !truncated_; }
  std::vector<intervals_problem> take() { return std::move(problems_); }

 private:
  std::vector<intervals_problem> problems_;
  std::size_t soft_ = 0;
  bool truncated_ = false;
};

// Tracks the JSON pointer of the value being parsed, to locate duplicate keys (which nlohmann
// would otherwise silently collapse to the last one).
class duplicate_key_finder {
 public:
  explicit duplicate_key_finder(problem_sink& sink) : sink_(sink) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.push_back({false, 0, {}, {}});
        break;
      case json::parse_event_t::array_start:
        frames_.push_back({true, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        auto& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) {
          sink_.add_soft(path(), fmt::format("duplicate key '{}'", f.key));
        }
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

 private:
  struct frame {
    bool array;
    std::size_t index;
    std::string key;
    std::set<std::string> keys;
  };

  void element_done() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }

  std::string path() const {
    std::string p;
    for (const auto& f : frames_) {
      p += '/';
      p += f.array ? std::to_string(f.index) : pointer_token(f.key);
    }
    return p;
  }

  problem_sink& sink_;
  std::vector<frame> frames_;
};

// Byte offset → "line L, column C" (1-based; columns count bytes).
std::string line_column(std::string_view text, std::size_t byte) {
  byte = std::min(byte, text.size());
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return fmt::format("line {}, column {}", line, column);
}

// Structural reading of the parsed document into the structs; semantic rules come after.
class reader {
 public:
  explicit reader(problem_sink& sink) : sink_(sink) {}

  std::optional<intervals_file> read(const json& root) {
    if (!root.is_object()) {
      sink_.add("", fmt::format("the document must be a JSON object, not {}", type_name(root)));
      return std::nullopt;
    }
    known_fields(root, "", {"format", "version", "task", "dt", "labels", "tracks", "beliefs"});
    const json* format = field(root, "", "format", true);
    if (format) {
      if (!format->is_string() || format->get<std::string>() != intervals_format_name) {
        sink_.add("/format",
                  fmt::format("expected \"{}\", found {}", intervals_format_name, show(*format)));
        return std::nullopt;  // another kind of file: the rest would only be noise
      }
    } else {
      return std::nullopt;
    }
    if (const json* version = field(root, "", "version", true)) {
      if (!version->is_number_integer() ||
          (version->get<std::int64_t>() != intervals_format_version &&
           version->get<std::int64_t>() != intervals_format_version_2)) {
        sink_.add("/version",
                  fmt::format("unsupported version {}: this maherp reads versions {} and {}",
                              show(*version), intervals_format_version,
                              intervals_format_version_2));
        return std::nullopt;
      }
      version_ = static_cast<int>(version->get<std::int64_t>());
    } else {
      return std::nullopt;
    }

    intervals_file file;
    if (const json* task = field(root, "", "task", true)) string_value(*task, "/task", file.task);
    if (const json* dt = field(root, "", "dt", true)) {
      if (!dt->is_number()) {
        sink_.add("/dt", fmt::format("must be a number of seconds, not {}", type_name(*dt)));
      } else {
        file.dt = dt->get<double>();
      }
    }
    if (const json* labels = field(root, "", "labels", false)) {
      std::vector<std::string> names;
      if (string_array(*labels, "/labels", names)) file.labels = std::move(names);
    }
    if (const json* tracks = field(root, "", "tracks", true)) {
      if (!tracks->is_array()) {
        sink_.add("/tracks", fmt::format("must be an array of tracks, not {}", type_name(*tracks)));
      } else {
        for (std::size_t i = 0; i < tracks->size() && !sink_.full(); ++i) {
          file.tracks.push_back(read_track((*tracks)[i], child("/tracks", i)));
        }
      }
    }
    if (const json* b = field(root, "", "beliefs", false)) {
      if (b->is_object()) {
        file.belief_sets.push_back(read_beliefs(*b, "/beliefs"));
      } else if (b->is_array()) {
        for (std::size_t i = 0; i < b->size() && !sink_.full(); ++i) {
          const json& one = (*b)[i];
          std::string at = child("/beliefs", i);
          if (!one.is_object()) {
            sink_.add(at, fmt::format("must be a beliefs object, not {}", type_name(one)));
            continue;
          }
          file.belief_sets.push_back(read_beliefs(one, at));
        }
      } else {
        sink_.add("/beliefs",
                  fmt::format("must be an object (or an array of them), not {}", type_name(*b)));
      }
    }
    return file;
  }

 private:
  // Fields whose name starts with "x-" are extensions that the reader ignores; any other name
  // outside `known` is an error (a misspelt "confidnce" would otherwise silently default to 1).
  void known_fields(const json& object, const std::string& at,
                    std::initializer_list<std::string_view> known) {
    for (auto it = object.begin(); it != object.end(); ++it) {
      const std::string& key = it.key();
      if (key.starts_with("x-")) continue;
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        std::string list;
        for (auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        sink_.add_soft(child(at, key),
                       fmt::format("unknown field '{}' (known here: {})", key, list));
      }
    }
  }

  const json* field(const json& object, const std::string& at, const char* name, bool required) {
    auto it = object.find(name);
    if (it == object.end()) {
      if (required) sink_.add(at, fmt::format("missing required field '{}'", name));
      return nullptr;
    }
    return &*it;
  }

  bool string_value(const json& v, const std::string& at, std::string& out) {
    if (!v.is_string()) {
      sink_.add(at, fmt::format("must be a string, not {}", type_name(v)));
      return false;
    }
    out = v.get<std::string>();
    return true;
  }

  bool string_array(const json& v, const std::string& at, std::vector<std::string>& out) {
    if (!v.is_array()) {
      sink_.add(at, fmt::format("must be an array of strings, not {}", type_name(v)));
      return false;
    }
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      std::string s;
      if (string_value(v[i], child(at, i), s)) {
        out.push_back(std::move(s));
      } else {
        ok = false;
      }
    }
    return ok;
  }

  // A sample index or level: a JSON integer in [0, max].
  bool integer_value(const json& v, const std::string& at, std::int64_t max, std::int64_t& out) {
    if (!v.is_number_integer()) {
      sink_.add(at,
                fmt::format("must be a non-negative integer, not {} {}", type_name(v), show(v)));
      return false;
    }
    if (v.is_number_unsigned()) {
      auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(max)) {
        sink_.add(at, fmt::format("{} is too large (at most {})", u, max));
        return false;
      }
      out = static_cast<std::int64_t>(u);
      return true;
    }
    auto s = v.get<std::int64_t>();
    if (s < 0) {
      sink_.add(at, fmt::format("must be non-negative, not {}", s));
      return false;
    }
    if (s > max) {
      sink_.add(at, fmt::format("{} is too large (at most {})", s, max));
      return false;
    }
    out = s;
    return true;
  }

  bool optional_stream(const json& object, const std::string& at, std::optional<std::string>& out) {
    auto it = object.find("stream");
    if (it == object.end() || it->is_null()) return true;
    std::string s;
    if (!string_value(*it, child(at, "stream"), s)) return false;
    out = std::move(s);
    return true;
  }

  track read_track(const json& v, const std::string& at) {
    track t;
    if (!v.is_object()) {
      sink_.add(at, fmt::format("must be a track object, not {}", type_name(v)));
      return t;
    }
    known_fields(v, at, {"name", "intervals"});
    if (const json* name = field(v, at, "name", true))
      string_value(*name, child(at, "name"), t.name);
    if (const json* list = field(v, at, "intervals", true)) {
      std::string list_at = child(at, "intervals");
      if (!list->is_array()) {
        sink_.add(list_at, fmt::format("must be an array of intervals, not {}", type_name(*list)));
      } else {
        t.intervals.reserve(list->size());
        for (std::size_t i = 0; i < list->size() && !sink_.full(); ++i) {
          t.intervals.push_back(read_interval((*list)[i], child(list_at, i)));
        }
      }
    }
    return t;
  }

  interval read_interval(const json& v, const std::string& at) {
    interval iv;
    if (!v.is_object()) {
      sink_.add(at, fmt::format("must be an interval object, not {}", type_name(v)));
      return iv;
    }
    known_fields(v, at, {"label", "level", "stream", "start", "end", "confidence"});
    if (const json* label = field(v, at, "label", true)) {
      string_value(*label, child(at, "label"), iv.label);
    }
    if (const json* level = field(v, at, "level", true)) {
      std::int64_t l = 0;
      if (integer_value(*level, child(at, "level"), 1000, l)) iv.level = static_cast<int>(l);
    }
    optional_stream(v, at, iv.stream);
    if (const json* start = field(v, at, "start", true)) {
      integer_value(*start, child(at, "start"), intervals_max_sample, iv.start);
    }
    if (const json* end = field(v, at, "end", true)) {
      integer_value(*end, child(at, "end"), intervals_max_sample, iv.end);
    }
    if (const json* c = field(v, at, "confidence", false)) {
      if (!c->is_number()) {
        sink_.add(child(at, "confidence"),
                  fmt::format("must be a number in [0, 1], not {}", type_name(*c)));
      } else {
        iv.confidence = c->get<double>();
      }
    }
    return iv;
  }

  beliefs read_beliefs(const json& v, const std::string& at) {
    beliefs b;
    known_fields(v, at, {"track", "stream", "level", "labels", "start", "values"});
    if (const json* t = field(v, at, "track", true)) string_value(*t, child(at, "track"), b.track);
    optional_stream(v, at, b.stream);
    if (const json* level = field(v, at, "level", false)) {
      std::int64_t h = 0;
      if (version_ < intervals_format_version_2) {
        sink_.add(child(at, "level"), "a beliefs block with a level needs version 2");
      } else if (integer_value(*level, child(at, "level"), 1000, h)) {
        b.level = static_cast<int>(h);
        if (b.stream) sink_.add(at, "a beliefs block has a stream or a level, not both");
      }
    }
    bool labels_ok = false;
    if (const json* labels = field(v, at, "labels", true)) {
      labels_ok = string_array(*labels, child(at, "labels"), b.labels);
    }
    if (const json* start = field(v, at, "start", true)) {
      integer_value(*start, child(at, "start"), intervals_max_sample, b.start);
    }
    const json* values = field(v, at, "values", true);
    if (!values || !labels_ok) return b;
    std::string values_at = child(at, "values");
    if (!values->is_array()) {
      sink_.add(values_at, fmt::format("must be an array of rows, not {}", type_name(*values)));
      return b;
    }
    const std::size_t columns = b.labels.size();
    b.values.reserve(values->size() * columns);
    for (std::size_t r = 0; r < values->size() && !sink_.full(); ++r) {
      const json& row = (*values)[r];
      std::string row_at = child(values_at, r);
      if (!row.is_array()) {
        sink_.add(row_at, fmt::format("must be an array of {} probabilities, not {}", columns,
                                      type_name(row)));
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
        const json& x = row[c];
        if (!x.is_number()) {
          sink_.add(child(row_at, c), fmt::format("must be a probability, not {}", type_name(x)));
          b.values.push_back(0.0);
        } else {
          b.values.push_back(x.get<double>());
        }
      }
    }
    return b;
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
    for (std::size_t r = 0; r < rows && !sink.full(); ++r) {
      std::string row_at = child(child(at, "values"), r);
      double sum = 0.0;
      bool row_ok = true;
      for (std::size_t c = 0; c < b.labels.size(); ++c) {
        double x = b.at(r, c);
        if (!(x >= 0.0 && x <= 1.0)) {
          sink.add(child(row_at, c), fmt::format("{} is not a probability in [0, 1]", x));
          row_ok = false;
        }
        sum += x;
      }
      if (row_ok && !(std::abs(sum - 1.0) <= beliefs_row_sum_tolerance)) {
        sink.add(row_at, fmt::format("the row sums to {:.6g}, not 1 (tolerance {})", sum,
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

}  // namespace

intervals_read_result parse_intervals(std::string_view json_text) {
  intervals_read_result result;
  problem_sink sink;
  json root;
  try {
    duplicate_key_finder finder(sink);
    root = json::parse(json_text.begin(), json_text.end(),
                       [&finder](int depth, json::parse_event_t event, json& parsed) {
                         return finder(depth, event, parsed);
                       });
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    // nlohmann's text starts "[json.exception.parse_error.101] parse error at line 1, ...: ";
    // keep only the explanation after the last ": " prefix it adds.
    auto pos = what.find("parse error");
    if (pos != std::string::npos) {
      auto colon = what.find(": ", pos);
      if (colon != std::string::npos) what = what.substr(colon + 2);
    }
    result.problems.push_back(
        {"", fmt::format("not valid JSON at {}: {}",
                         line_column(json_text, e.byte ? e.byte - 1 : 0), what)});
    return result;
  } catch (const std::exception& e) {
    result.problems.push_back({"", fmt::format("not valid JSON: {}", e.what())});
    return result;
  }
  reader r(sink);
  std::optional<intervals_file> file = r.read(root);
  // The semantic rules run only when every value was read: a missing "end" read as 0 would
  // otherwise also be reported as "end must be greater than start".
  if (file && sink.values_sound()) validate_into(*file, sink);
  result.problems = sink.take();
  if (result.problems.empty() && file) result.file = std::move(file);
  return result;
}

intervals_read_result read_intervals_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (!in || std::filesystem::is_directory(path, ec)) {
    intervals_read_result result;
    result.io_error = true;
    result.problems.push_back({"", fmt::format("cannot read '{}'", path.string())});
    return result;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    intervals_read_result result;
    result.io_error = true;
    result.problems.push_back({"", fmt::format("cannot read '{}'", path.string())});
    return result;
  }
  return parse_intervals(buffer.str());
}

std::vector<intervals_problem> validate_intervals(const intervals_file& file) {
  problem_sink sink;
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
    for (std::size_t r = 0; r < rows; ++r) {
      out += r ? ",\n" : "\n";
      out += indent + "    [";
      for (std::size_t c = 0; c < b.labels.size(); ++c) {
        if (c) out += ", ";
        out += dump(json(b.at(r, c)));
      }
      out += "]";
    }
    out += rows ? "\n" + indent + "  ]\n" : "]\n";
    out += indent + "}";
  };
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
