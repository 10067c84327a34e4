// The `maherp.tables` JSON form: deterministic writer, and a loader that turns JSON into tables.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "maherp/runtime/detail/json_reader.hpp"
#include "maherp/runtime/read_file.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_json.hpp"
#include "tables_detail.hpp"

namespace maherp::runtime {

using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Writer

namespace {

ojson names_of(const tables& t, const std::vector<int>& indices) {
  ojson a = ojson::array();
  for (int i : indices) a.push_back(t.labels[static_cast<std::size_t>(i)].name);
  return a;
}

ojson rule_json(const tables& t, const pair_rule& r) {
  ojson o = ojson::object();
  o["a"] = t.labels[static_cast<std::size_t>(r.a)].name;
  o["b"] = t.labels[static_cast<std::size_t>(r.b)].name;
  o["relations"] = r.relations;
  o["confidence"] = r.confidence;
  return o;
}

ojson matrix_json(const std::vector<relation_mask>& m, std::size_t n) {
  ojson rows = ojson::array();
  for (std::size_t i = 0; i < n; ++i) {
    ojson row = ojson::array();
    for (std::size_t j = 0; j < n; ++j) row.push_back(m[i * n + j]);
    rows.push_back(std::move(row));
  }
  return rows;
}

ojson to_json(const tables& t) {
  ojson o = ojson::object();
  o["format"] = tables_format_name;
  o["version"] = tables_format_version;
  o["task"] = t.task;
  o["dt"] = t.dt;
  o["source"] = ojson{{"file", t.source_file}, {"fnv1a64", t.source_hash}};

  ojson channels = ojson::array();
  for (const auto& c : t.channels) {
    channels.push_back(
        ojson{{"name", c.name}, {"unit", c.unit.empty() ? ojson(nullptr) : ojson(c.unit)}});
  }
  o["observation"] = ojson{{"channels", std::move(channels)}};

  ojson streams = ojson::array();
  for (const auto& s : t.streams) {
    ojson so = ojson::object();
    so["name"] = s.name;
    so["labels"] = names_of(t, s.labels);
    so["initial"] = s.initial;
    ojson rows = ojson::array();
    const std::size_t n = s.labels.size(), c = s.columns();
    for (std::size_t i = 0; i < n; ++i) {
      rows.push_back(
          std::vector<double>(s.transitions.begin() + static_cast<std::ptrdiff_t>(i * c),
                              s.transitions.begin() + static_cast<std::ptrdiff_t>((i + 1) * c)));
    }
    so["transitions"] = std::move(rows);
    streams.push_back(std::move(so));
  }
  o["streams"] = std::move(streams);

  ojson levels = ojson::array();
  for (const auto& l : t.levels) {
    ojson lo = ojson::object();
    lo["index"] = l.index;
    lo["name"] = l.name;
    lo["labels"] = names_of(t, l.labels);
    ojson comp = ojson::array();
    for (const auto& r : l.composition) comp.push_back(rule_json(t, r));
    lo["composition"] = std::move(comp);
    levels.push_back(std::move(lo));
  }
  o["levels"] = std::move(levels);

  ojson labels = ojson::array();
  for (std::size_t i = 0; i < t.labels.size(); ++i) {
    const auto& l = t.labels[i];
    ojson lo = ojson::object();
    lo["index"] = i;
    lo["name"] = l.name;
    lo["level"] = l.level;
    lo["stream"] =
        l.stream >= 0 ? ojson(t.streams[static_cast<std::size_t>(l.stream)].name) : ojson(nullptr);
    ojson d = ojson::object();
    d["min"] = l.duration.min;
    d["max"] = l.duration.max;
    d["pmf"] = l.duration.pmf;
    d["survival"] = l.duration.survival;
    d["hazard"] = l.duration.hazard;
    lo["duration"] = std::move(d);
    labels.push_back(std::move(lo));
  }
  o["labels"] = std::move(labels);

  ojson adm = ojson::object();
  {
    ojson all = ojson::array();
    for (const auto& l : t.labels) all.push_back(l.name);
    adm["labels"] = std::move(all);
  }
  adm["masks"] = matrix_json(t.admissible.masks, t.labels.size());
  ojson soft = ojson::array();
  for (const auto& r : t.admissible.soft) soft.push_back(rule_json(t, r));
  adm["soft"] = std::move(soft);
  o["admissible"] = std::move(adm);

  ojson composites = ojson::array();
  for (const auto& c : t.composites) {
    ojson co = ojson::object();
    co["name"] = c.name;
    co["level"] = c.level;
    ojson slots = ojson::array();
    for (const auto& s : c.slots)
      slots.push_back(ojson{{"name", s.name}, {"labels", names_of(t, s.labels)}});
    co["slots"] = std::move(slots);
    co["relations"] = matrix_json(c.relations, c.slots.size());
    co["closed"] = c.closed;
    co["duration"] = ojson{{"min", c.duration_min},
                           {"max", c.duration_max},
                           {"from", c.duration_source == hull_source::network  ? "network"
                                    : c.duration_source == hull_source::within ? "within"
                                                                               : "slots"}};
    composites.push_back(std::move(co));
  }
  o["composites"] = std::move(composites);

  ojson predictors = ojson::array();
  for (const auto& p : t.predictors) {
    ojson po = ojson::object();
    po["kind"] = p.kind == predictor_kind::motion ? "motion" : "classifier";
    po["path"] = p.path;
    po["written_path"] = p.written_path;
    po["labels"] = names_of(t, p.labels);
    po["window"] = p.window > 0 ? ojson(p.window) : ojson(nullptr);
    po["horizon"] = p.horizon > 0 ? ojson(p.horizon) : ojson(nullptr);
    predictors.push_back(std::move(po));
  }
  o["predictors"] = std::move(predictors);
  return o;
}

bool is_scalar(const ojson& v) {
  return !v.is_structured();
}

bool scalar_array(const ojson& v) {
  if (!v.is_array()) return false;
  for (const auto& e : v)
    if (!is_scalar(e)) return false;
  return true;
}

// Small objects of scalars and scalar arrays go on one line; so do arrays of scalars, however
// long (a pmf, a mask row); everything else gets one member per line.
bool one_line(const ojson& v) {
  if (is_scalar(v) || scalar_array(v) || v.empty()) return true;
  if (!v.is_object()) return false;
  std::size_t width = 0;
  for (const auto& [k, e] : v.items()) {
    if (!is_scalar(e) && !scalar_array(e)) return false;
    width += k.size() + (is_scalar(e) ? 8 : e.size() * 8);
  }
  return width <= 96;
}

void emit(const ojson& v, int indent, std::string& out) {
  if (one_line(v)) {
    out += v.dump(-1, ' ', false, ojson::error_handler_t::strict);
    return;
  }
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  const bool object = v.is_object();
  out += object ? "{\n" : "[\n";
  bool first = true;
  for (const auto& [k, e] : v.items()) {
    if (!first) out += ",\n";
    first = false;
    out += pad;
    if (object) {
      out += ojson(k).dump();
      out += ": ";
    }
    emit(e, indent + 2, out);
  }
  out += '\n';
  out.append(static_cast<std::size_t>(indent), ' ');
  out += object ? '}' : ']';
}

}  // namespace

std::string write_tables(const tables& t) {
  std::string out;
  emit(to_json(t), 0, out);
  out += '\n';
  return out;
}

// ---------------------------------------------------------------------------------------------
// Loader: JSON to tables, checking types, sizes and names (every problem, each at its JSON
// pointer); then, when the structure is sound, validate_tables for the rules.

namespace {

using detail::json_object;
using detail::pointer_child;
using detail::problem_sink;

std::string at(const std::string& base, std::string_view key) {
  return pointer_child(base, key);
}
std::string at(const std::string& base, std::size_t index) {
  return pointer_child(base, index);
}

constexpr std::int64_t int_max = std::numeric_limits<int>::max();

// Reads the structure of a tables document into `t`. Problems go to the sink; whatever could not
// be read is left empty, and a part that depends on it (a list of label names, a matrix of a
// given size) is skipped, so that one mistake is reported once.
class loader {
 public:
  loader(problem_sink& sink, tables& t) : sink_(sink), t_(t) {}

  void read(const json& root) {
    json_object doc(root, "", sink_,
                    {"format", "version", "task", "dt", "source", "observation", "streams",
                     "levels", "labels", "admissible", "composites", "predictors"});
    if (!doc.ok()) return;
    const json* f = doc.required("format");
    if (!f) return;
    if (!f->is_string() || f->get<std::string>() != tables_format_name) {
      sink_.add("/format", fmt::format("is {}, not \"{}\": this is not a tables file",
                                       detail::show_value(*f), tables_format_name));
      return;  // another kind of file: the rest would only be noise
    }
    const json* ver = doc.required("version");
    if (!ver) return;
    if (!ver->is_number_integer() || ver->get<std::int64_t>() != tables_format_version) {
      sink_.add("/version", fmt::format("is {}; this loader reads version {} only",
                                        detail::show_value(*ver), tables_format_version));
      return;
    }
    if (auto task = doc.string("task")) t_.task = std::move(*task);
    if (auto dt = doc.number("dt")) t_.dt = *dt;
    if (auto src = doc.object("source", {"file", "fnv1a64"}); src.ok()) {
      if (auto file = src.string("file")) t_.source_file = std::move(*file);
      if (auto hash = src.string("fnv1a64")) t_.source_hash = std::move(*hash);
    }
    read_channels(doc.object("observation", {"channels"}));

    // Labels first: every other section refers to them by name.
    const json* labels = doc.array("labels");
    if (labels && labels->size() > tables_max_labels) {
      sink_.add("/labels", fmt::format("has {} labels; at most {} are supported", labels->size(),
                                       tables_max_labels));
      labels = nullptr;
    }
    const json* streams = doc.array("streams");
    if (streams && streams->size() > tables_max_labels) {
      sink_.add("/streams", "has more streams than labels can fill");
      streams = nullptr;
    }
    if (streams) read_stream_names(*streams);
    const json* levels = doc.array("levels");
    level_count_ =
        levels ? static_cast<int>(std::min<std::size_t>(levels->size(), tables_max_labels)) : 0;
    // Without the label list no name can be resolved: the sections that name labels would only
    // repeat that problem.
    if (!labels) return;
    read_labels(*labels);
    if (!names_ok_) return;
    if (streams && streams_ok_) read_streams(*streams);
    if (levels) read_levels(*levels);
    read_admissible(doc.object("admissible", {"labels", "masks", "soft"}));
    if (const json* composites = doc.array("composites")) read_composites(*composites);
    if (const json* predictors = doc.array("predictors")) read_predictors(*predictors);
  }

 private:
  void read_channels(const json_object& obs) {
    const json* ch = obs.array("channels");
    if (!ch) return;
    for (std::size_t k = 0; k < ch->size(); ++k) {
      json_object c((*ch)[k], at(obs.at("channels"), k), sink_, {"name", "unit"});
      channel_table ct;
      if (auto name = c.string("name")) ct.name = std::move(*name);
      if (auto unit = c.string_or_null("unit", true)) ct.unit = unit->value_or("");
      t_.channels.push_back(std::move(ct));
    }
  }

  void read_stream_names(const json& streams) {
    for (std::size_t s = 0; s < streams.size(); ++s) {
      const std::string w = at("/streams", s);
      stream_table st;
      if (!streams[s].is_object()) {
        sink_.add(w, fmt::format("must be an object, not {}", detail::type_phrase(streams[s])));
        streams_ok_ = false;
      } else if (auto it = streams[s].find("name"); it == streams[s].end()) {
        sink_.add(w, "missing required field 'name'");
        streams_ok_ = false;
      } else if (auto name = detail::read_string(*it, at(w, "name"), sink_)) {
        if (!stream_index_.emplace(*name, static_cast<int>(s)).second) {
          sink_.add(at(w, "name"), fmt::format("stream '{}' is listed twice", *name));
        }
        st.name = std::move(*name);
      } else {
        streams_ok_ = false;
      }
      t_.streams.push_back(std::move(st));
    }
  }

  // A name of a label of these tables: its index, or nullopt (reported).
  std::optional<int> label(const json& v, const std::string& where) {
    auto name = detail::read_string(v, where, sink_);
    if (!name) return std::nullopt;
    auto it = labels_.find(*name);
    if (it == labels_.end()) {
      sink_.add(where, fmt::format("'{}' is not a label of these tables", *name));
      return std::nullopt;
    }
    return it->second;
  }

  std::optional<std::vector<int>> label_list(const json_object& o, std::string_view key) {
    const json* v = o.array(key);
    if (!v) return std::nullopt;
    std::vector<int> out;
    out.reserve(v->size());
    bool ok = true;
    for (std::size_t k = 0; k < v->size() && !sink_.full(); ++k) {
      if (auto i = label((*v)[k], at(o.at(key), k))) {
        out.push_back(*i);
      } else {
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    return out;
  }

  // An array of exactly `expected` finite numbers.
  bool numbers(const json_object& o, std::string_view key, std::size_t expected, const char* what,
               std::vector<double>& out) {
    const json* v = o.array(key);
    if (!v) return false;
    return numbers_at(*v, o.at(key), expected, what, out);
  }

  bool numbers_at(const json& v, const std::string& where, std::size_t expected, const char* what,
                  std::vector<double>& out) {
    if (!detail::read_array(v, where, sink_)) return false;
    if (v.size() != expected) {
      sink_.add(where, fmt::format("has {} entries, but {} needs {}", v.size(), what, expected));
      return false;
    }
    auto xs = detail::read_numbers(v, where, sink_);
    if (!xs) return false;
    out = std::move(*xs);
    return true;
  }

  std::optional<relation_mask> mask(const json& e, const std::string& where) {
    if (e.is_number_integer() && !e.is_number_unsigned() && e.get<std::int64_t>() < 0) {
      sink_.add(where, fmt::format("{} is below 0", e.get<std::int64_t>()));
      return std::nullopt;
    }
    if (e.is_number_integer() && e.get<std::uint64_t>() > all_relations) {
      sink_.add(where, fmt::format("{} is not a relation mask (13 bits, at most {})",
                                   e.get<std::uint64_t>(), all_relations));
      return std::nullopt;
    }
    auto x = detail::read_integer(e, where, sink_, 0, all_relations);
    if (!x) return std::nullopt;
    return static_cast<relation_mask>(*x);
  }

  // An n × n matrix of relation masks into row-major storage.
  void masks(const json_object& o, std::string_view key, std::size_t n, const char* what,
             std::vector<relation_mask>& out) {
    const json* v = o.array(key);
    if (!v) return;
    const std::string where = o.at(key);
    if (v->size() != n) {
      sink_.add(where, fmt::format("has {} rows, but {} needs {}", v->size(), what, n));
      return;
    }
    out.assign(n * n, 0);
    for (std::size_t i = 0; i < n && !sink_.full(); ++i) {
      const json& row = (*v)[i];
      const std::string rw = at(where, i);
      if (!detail::read_array(row, rw, sink_)) continue;
      if (row.size() != n) {
        sink_.add(rw, fmt::format("has {} entries, but {} needs {}", row.size(), what, n));
        continue;
      }
      for (std::size_t j = 0; j < n; ++j) {
        const json& e = row[j];
        // The common case without building the element's pointer (L × L of them).
        if (e.is_number_unsigned() && e.get<std::uint64_t>() <= all_relations) {
          out[i * n + j] = static_cast<relation_mask>(e.get<std::uint64_t>());
        } else if (auto m = mask(e, at(rw, j))) {
          out[i * n + j] = *m;
        }
      }
    }
  }

  std::optional<pair_rule> rule(const json& v, const std::string& where) {
    json_object o(v, where, sink_, {"a", "b", "relations", "confidence"});
    if (!o.ok()) return std::nullopt;
    pair_rule r;
    const json* a = o.required("a");
    const json* b = o.required("b");
    auto ia = a ? label(*a, o.at("a")) : std::nullopt;
    auto ib = b ? label(*b, o.at("b")) : std::nullopt;
    auto rel = o.integer("relations", 0, all_relations);
    auto c = o.number("confidence");
    if (!ia || !ib || !rel || !c) return std::nullopt;
    r.a = *ia;
    r.b = *ib;
    r.relations = static_cast<relation_mask>(*rel);
    r.confidence = *c;
    return r;
  }

  void read_labels(const json& labels) {
    t_.labels.resize(labels.size());
    // Names first, so that a composite's name can be checked wherever it is listed.
    for (std::size_t i = 0; i < labels.size() && !sink_.full(); ++i) {
      const std::string w = at("/labels", i);
      json_object l(labels[i], w, sink_, {"index", "name", "level", "stream", "duration"});
      if (!l.ok()) {
        names_ok_ = false;
        continue;
      }
      label_table& lt = t_.labels[i];
      if (const json* index = l.required("index")) {
        if (auto x = detail::read_integer(*index, l.at("index"), sink_, 0,
                                          static_cast<std::int64_t>(tables_max_labels));
            x && *x != static_cast<std::int64_t>(i)) {
          sink_.add(l.at("index"), fmt::format("is {}, but the label is at position {}", *x, i));
        }
      }
      if (auto name = l.string("name")) {
        lt.name = std::move(*name);
        if (!labels_.emplace(lt.name, static_cast<int>(i)).second) {
          sink_.add(l.at("name"), fmt::format("label '{}' is listed twice", lt.name));
        }
      } else {
        names_ok_ = false;
      }
      if (auto level = l.integer("level", 0, std::max(0, level_count_ - 1))) {
        lt.level = static_cast<int>(*level);
      }
      if (auto st = l.string_or_null("stream", true); st && *st) {
        auto it = stream_index_.find(**st);
        if (it == stream_index_.end()) {
          sink_.add(l.at("stream"), fmt::format("'{}' is not a stream", **st));
        } else {
          lt.stream = it->second;
        }
      }
      read_duration(l.object("duration", {"min", "max", "pmf", "survival", "hazard"}), lt.duration);
    }
  }

  void read_duration(const json_object& d, duration_table& out) {
    if (!d.ok()) return;
    auto min = d.integer("min", 1, int_max);
    auto max = min ? d.integer("max", *min, int_max) : d.integer("max", 1, int_max);
    if (!min || !max) return;
    out.min = static_cast<int>(*min);
    out.max = static_cast<int>(*max);
    const std::int64_t width = *max - *min + 1;
    if (width > tables_max_support) {
      sink_.add(d.at("max"),
                fmt::format("the support [{}, {}] has {} samples; at most {} are supported", *min,
                            *max, width, tables_max_support));
      return;
    }
    const auto n = static_cast<std::size_t>(width);
    bool ok = numbers(d, "pmf", n, "the support [min, max]", out.pmf);
    ok = numbers(d, "survival", n, "the support [min, max]", out.survival) && ok;
    ok = numbers(d, "hazard", n, "the support [min, max]", out.hazard) && ok;
    if (ok) derive_duration_logs(out);
  }

  void read_streams(const json& streams) {
    for (std::size_t s = 0; s < streams.size() && !sink_.full(); ++s) {
      json_object o(streams[s], at("/streams", s), sink_,
                    {"name", "labels", "initial", "transitions"});
      stream_table& st = t_.streams[s];
      auto labels = label_list(o, "labels");
      if (!labels) continue;
      st.labels = std::move(*labels);
      const std::size_t n = st.labels.size();
      numbers(o, "initial", n, "the stream's labels", st.initial);
      const json* rows = o.array("transitions");
      if (!rows) continue;
      const std::string tw = o.at("transitions");
      if (rows->size() != n) {
        sink_.add(tw, fmt::format("has {} rows, but the stream has {} labels", rows->size(), n));
        continue;
      }
      st.transitions.assign(n * (n + 1), 0.0);
      std::vector<double> row;
      for (std::size_t i = 0; i < n && !sink_.full(); ++i) {
        if (numbers_at((*rows)[i], at(tw, i), n + 1, "one column per label and one for 'end'",
                       row)) {
          std::copy(row.begin(), row.end(),
                    st.transitions.begin() + static_cast<std::ptrdiff_t>(i * (n + 1)));
        }
      }
    }
  }

  void read_levels(const json& levels) {
    for (std::size_t h = 0; h < levels.size() && !sink_.full(); ++h) {
      json_object o(levels[h], at("/levels", h), sink_, {"index", "name", "labels", "composition"});
      if (!o.ok()) continue;
      level_table lt;
      if (auto index = o.integer("index", 0, static_cast<std::int64_t>(tables_max_labels))) {
        lt.index = static_cast<int>(*index);
      }
      if (auto name = o.string("name")) lt.name = std::move(*name);
      if (auto labels = label_list(o, "labels")) lt.labels = std::move(*labels);
      if (const json* comp = o.array("composition")) {
        for (std::size_t k = 0; k < comp->size() && !sink_.full(); ++k) {
          if (auto r = rule((*comp)[k], at(o.at("composition"), k))) {
            lt.composition.push_back(*r);
          }
        }
      }
      t_.levels.push_back(std::move(lt));
    }
  }

  void read_admissible(const json_object& adm) {
    if (!adm.ok()) return;
    if (auto all = adm.strings("labels")) {
      if (all->size() != t_.labels.size()) {
        sink_.add(adm.at("labels"), fmt::format("has {} names, but there are {} labels",
                                                all->size(), t_.labels.size()));
      } else {
        for (std::size_t i = 0; i < all->size(); ++i) {
          if ((*all)[i] != t_.labels[i].name) {
            sink_.add(at(adm.at("labels"), i),
                      fmt::format("is {}, but label {} is '{}'",
                                  detail::show_value(json((*all)[i])), i, t_.labels[i].name));
          }
        }
      }
    }
    masks(adm, "masks", t_.labels.size(), "L × L (one per label pair)", t_.admissible.masks);
    if (const json* soft = adm.array("soft")) {
      for (std::size_t k = 0; k < soft->size() && !sink_.full(); ++k) {
        if (auto r = rule((*soft)[k], at(adm.at("soft"), k))) t_.admissible.soft.push_back(*r);
      }
    }
  }

  void read_composites(const json& composites) {
    for (std::size_t c = 0; c < composites.size() && !sink_.full(); ++c) {
      json_object co(composites[c], at("/composites", c), sink_,
                     {"name", "level", "slots", "relations", "closed", "duration"});
      if (!co.ok()) continue;
      composite_table ct;
      if (const json* name = co.required("name")) {
        if (auto l = label(*name, co.at("name"))) {
          ct.label = *l;
          ct.name = t_.labels[static_cast<std::size_t>(*l)].name;
          int& composite = t_.labels[static_cast<std::size_t>(*l)].composite;
          if (composite >= 0) {
            sink_.add(co.at("name"), fmt::format("composite '{}' is listed twice", ct.name));
          } else {
            composite = static_cast<int>(t_.composites.size());
          }
        }
      }
      if (auto level = co.integer("level", 1, std::max(1, level_count_ - 1))) {
        ct.level = static_cast<int>(*level);
      }
      bool slots_ok = false;
      if (const json* slots = co.array("slots")) {
        const std::string sw = co.at("slots");
        if (slots->size() > tables_max_slots) {
          sink_.add(sw, fmt::format("has {} slots; at most {} are supported", slots->size(),
                                    tables_max_slots));
        } else {
          slots_ok = true;
          for (std::size_t k = 0; k < slots->size(); ++k) {
            json_object so((*slots)[k], at(sw, k), sink_, {"name", "labels"});
            slot_table s;
            if (auto name = so.string("name")) s.name = std::move(*name);
            if (auto labels = label_list(so, "labels")) s.labels = std::move(*labels);
            ct.slots.push_back(std::move(s));
          }
        }
      }
      if (slots_ok) {
        masks(co, "relations", ct.slots.size(), "S × S (one per slot pair)", ct.relations);
      }
      if (auto closed = co.boolean("closed")) ct.closed = *closed;
      if (auto d = co.object("duration", {"min", "max", "from"}); d.ok()) {
        if (auto min = d.integer("min", 1, int_max)) ct.duration_min = static_cast<int>(*min);
        if (auto max = d.integer("max", 1, int_max)) ct.duration_max = static_cast<int>(*max);
        if (auto from = d.string("from")) {
          if (*from == "network") {
            ct.duration_source = hull_source::network;
          } else if (*from == "within") {
            ct.duration_source = hull_source::within;
          } else if (*from == "slots") {
            ct.duration_source = hull_source::slots;
          } else {
            sink_.add(
                d.at("from"),
                fmt::format("is \"{}\"; it must be \"network\", \"within\" or \"slots\"", *from));
          }
        }
      }
      t_.composites.push_back(std::move(ct));
    }
  }

  void read_predictors(const json& predictors) {
    for (std::size_t k = 0; k < predictors.size() && !sink_.full(); ++k) {
      json_object p(predictors[k], at("/predictors", k), sink_,
                    {"kind", "path", "written_path", "labels", "window", "horizon"});
      if (!p.ok()) continue;
      predictor_table pt;
      if (auto kind = p.string("kind")) {
        if (*kind == "motion") {
          pt.kind = predictor_kind::motion;
        } else if (*kind == "classifier") {
          pt.kind = predictor_kind::classifier;
        } else {
          sink_.add(p.at("kind"),
                    fmt::format("is \"{}\"; it must be \"motion\" or \"classifier\"", *kind));
        }
      }
      if (auto path = p.string("path")) pt.path = std::move(*path);
      if (auto written = p.string("written_path")) pt.written_path = std::move(*written);
      if (auto labels = label_list(p, "labels")) pt.labels = std::move(*labels);
      if (auto w = p.integer_or_null("window", 1, int_max, true)) {
        pt.window = static_cast<int>(w->value_or(0));
      }
      if (auto h = p.integer_or_null("horizon", 1, int_max, true)) {
        pt.horizon = static_cast<int>(h->value_or(0));
      }
      t_.predictors.push_back(std::move(pt));
    }
  }

  problem_sink& sink_;
  tables& t_;
  std::unordered_map<std::string, int> labels_;
  std::unordered_map<std::string, int> stream_index_;
  bool streams_ok_ = true;
  // Every label has a name: references by name can be resolved without reporting a name that
  // is only unknown because its label was unreadable.
  bool names_ok_ = true;
  int level_count_ = 0;
};

result<tables> failed(std::vector<problem> problems) {
  return result<tables>::fail(std::move(problems));
}

}  // namespace

result<tables> load_tables(std::string_view json_text) {
  problem_sink sink(tables_max_problems);
  std::optional<json> doc = detail::parse_json(json_text, sink);
  if (!doc) return failed(sink.take());
  try {
    tables t;
    loader(sink, t).read(*doc);
    if (!sink.empty()) return failed(sink.take());
    // The rules run on tables whose every field was read: they report the first broken one.
    if (auto p = validate_tables(t)) return failed({std::move(*p)});
    return result<tables>::ok(std::move(t));
  } catch (const std::bad_alloc&) {
    return failed({{"", "the tables do not fit in memory"}});
  } catch (const std::exception& e) {
    // nlohmann throws only when a check above is missing; report it, never crash.
    return failed({{"", fmt::format("unreadable tables: {}", e.what())}});
  }
}

result<tables> load_tables_file(const std::filesystem::path& path) {
  result<std::string> bytes = read_file(path);
  if (!bytes) return result<tables>::fail(bytes);
  // The binary encoding begins with its magic; anything else is read as JSON.
  if (!is_tables_binary(*bytes)) return load_tables(*bytes);
  return load_tables_binary(*bytes);
}

}  // namespace maherp::runtime
