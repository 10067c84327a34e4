// The evidence CSV reader (every problem located by line and column) and its writer.
#include "maherp/runtime/evidence_file.hpp"
#include "maherp/runtime/read_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace maherp::runtime {
namespace {

struct field {
  std::string_view text;  // trimmed of spaces and tabs
  int column = 1;         // 1-based byte column of the field's first character (after trimming)
};

// Splits one line (without its line end) at commas into out (its capacity reused row to row).
void split_into(std::string_view line, std::vector<field>& out) {
  out.clear();
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::size_t a = begin, b = end;
    while (a < b && (line[a] == ' ' || line[a] == '\t')) ++a;
    while (b > a && (line[b - 1] == ' ' || line[b - 1] == '\t')) --b;
    out.push_back({line.substr(a, b - a), static_cast<int>(a) + 1});
    if (comma == std::string_view::npos) break;
    begin = comma + 1;
  }
}

std::vector<field> split(std::string_view line) {
  std::vector<field> out;
  split_into(line, out);
  return out;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return (x | 0x20) == (y | 0x20);
         });
}

// Shown text of a field in a message: cut long fields, escape control bytes.
std::string shown(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", c);
    else
      out += static_cast<char>(c);
  }
  if (s.size() > 40) out += "...";
  return out;
}

// A log-likelihood: a finite decimal number or -inf (also -infinity, any case). nullopt and a
// reason otherwise.
std::optional<double> parse_log_likelihood(std::string_view s, std::string& reason) {
  if (s.empty()) {
    reason = "an empty value; write a number or -inf";
    return std::nullopt;
  }
  std::string_view body = s;
  bool negative = false;
  if (body.front() == '+' || body.front() == '-') {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  if (iequals(body, "inf") || iequals(body, "infinity")) {
    if (negative) return -std::numeric_limits<double>::infinity();
    reason = fmt::format("'{}' is +infinity; a log-likelihood is at most finite (-inf is allowed)",
                         shown(s));
    return std::nullopt;
  }
  if (iequals(body, "nan")) {
    reason = fmt::format("'{}' is not a number (NaN); write a number or -inf", shown(s));
    return std::nullopt;
  }
  double v = 0;
  const auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), v);
  // from_chars would also take "inf"/"nan" spellings such as "infin"; only digits count here.
  const bool digits = !body.empty() && (std::isdigit(static_cast<unsigned char>(body.front())) ||
                                        body.front() == '.');
  if (!digits || ptr != body.data() + body.size() ||
      (ec != std::errc() && ec != std::errc::result_out_of_range)) {
    reason = fmt::format("'{}' is not a number; write a decimal number or -inf", shown(s));
    return std::nullopt;
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
    reason = fmt::format("'{}' is outside the range of a double", shown(s));
    return std::nullopt;
  }
  return negative ? -v : v;
}

class problem_sink {
 public:
  void add(int line, int column, std::string reason) {
    if (full_) return;
    if (problems_.size() + 1 >= evidence_max_problems) {
      problems_.push_back({{}, "too many problems; stopping here", line, column});
      full_ = true;
      return;
    }
    problems_.push_back({{}, std::move(reason), line, column});
  }
  bool full() const { return full_; }
  bool empty() const { return problems_.empty(); }
  std::vector<problem> take() { return std::move(problems_); }

 private:
  std::vector<problem> problems_;
  bool full_ = false;
};

}  // namespace

result<evidence_table> parse_evidence(std::string_view csv, const tables& t) {
  problem_sink sink;
  if (csv.starts_with("\xEF\xBB\xBF")) csv.remove_prefix(3);
  if (csv.empty())
    return result<evidence_table>::fail(
        "the file is empty; expected the header t,<level-0 labels>");
  // Lines, each without its "\n" or "\r\n"; a final newline ends the last line.
  std::vector<std::string_view> lines;
  for (std::size_t begin = 0; begin < csv.size();) {
    std::size_t nl = csv.find('\n', begin);
    std::size_t end = nl == std::string_view::npos ? csv.size() : nl;
    std::string_view line = csv.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    begin = nl + 1;
  }

  // Header: t, then every level-0 label once, in any order.
  const auto header = split(lines.front());
  if (header.front().text != "t") {
    sink.add(1, header.front().column,
             fmt::format("the first column must be 't', not '{}'", shown(header.front().text)));
  }
  std::vector<int> column_label(header.size(), -1);  // label index of each column; -1 for t
  std::map<int, int> seen;                           // label -> its column
  for (std::size_t c = 1; c < header.size(); ++c) {
    const field& f = header[c];
    if (f.text.empty()) {
      sink.add(1, f.column, "an empty column name; every column after 't' names a level-0 label");
      continue;
    }
    auto label = t.find_label(f.text);
    if (!label) {
      sink.add(1, f.column, fmt::format("unknown label '{}'", shown(f.text)));
      continue;
    }
    const auto& l = t.labels[static_cast<std::size_t>(*label)];
    if (l.level != 0) {
      sink.add(1, f.column,
               fmt::format("'{}' is a composite (level {}); evidence gives level-0 labels only",
                           l.name, l.level));
      continue;
    }
    if (auto [it, fresh] = seen.emplace(*label, f.column); !fresh) {
      sink.add(1, f.column,
               fmt::format("label '{}' has a second column (the first is at column {})", l.name,
                           it->second));
      continue;
    }
    column_label[c] = *label;
  }
  for (std::size_t l = 0; l < t.labels.size(); ++l) {
    if (t.labels[l].level == 0 && !seen.contains(static_cast<int>(l))) {
      sink.add(1, static_cast<int>(lines.front().size()) + 1,
               fmt::format("the header has no column for level-0 label '{}'", t.labels[l].name));
    }
  }

  // Rows: t = 0, 1, 2, ... with one value per header column.
  evidence_table e;
  e.label_count = t.labels.size();
  std::int64_t previous = -1;
  std::size_t last = lines.size();
  if (last > 1 && lines.back().empty()) --last;  // the final newline
  if (last == 1) sink.add(2, 1, "no samples: expected rows t = 0, 1, 2, ... after the header");
  std::vector<double> row(e.label_count, 0.0);
  std::vector<field> fields;
  // One allocation for the values: a sound row takes at least 2 bytes per header column (a digit
  // and a comma or the line end), which bounds the reservation by the text's size even when the
  // rows are not sound.
  if (last > 1)
    e.values.reserve(std::min(last - 1, csv.size() / (2 * header.size()) + 1) * e.label_count);
  for (std::size_t i = 1; i < last && !sink.full(); ++i) {
    const int line_no = static_cast<int>(i) + 1;
    if (lines[i].empty()) {
      sink.add(line_no, 1, "an empty line; every line after the header is one sample");
      continue;
    }
    split_into(lines[i], fields);
    std::int64_t tv = 0;
    const field& tf = fields.front();
    const auto [ptr, ec] = std::from_chars(tf.text.data(), tf.text.data() + tf.text.size(), tv);
    if (tf.text.empty() || ec != std::errc() || ptr != tf.text.data() + tf.text.size() || tv < 0) {
      sink.add(line_no, tf.column,
               fmt::format("t '{}' is not a sample index (a whole number from 0)", shown(tf.text)));
    } else if (tv > evidence_max_samples) {
      sink.add(line_no, tf.column,
               fmt::format("t = {} is beyond the largest sample index supported ({})", tv,
                           evidence_max_samples));
      break;
    } else if (tv == previous) {
      sink.add(line_no, tf.column, fmt::format("t = {} is repeated", tv));
    } else if (tv < previous) {
      sink.add(line_no, tf.column,
               fmt::format("t = {} is out of order: it comes after t = {}", tv, previous));
    } else {
      if (tv != previous + 1) {
        sink.add(line_no, tf.column,
                 tv == previous + 2
                     ? fmt::format("t = {} is missing (this row has t = {})", previous + 1, tv)
                     : fmt::format("t = {} .. {} are missing (this row has t = {})", previous + 1,
                                   tv - 1, tv));
      }
      previous = tv;
    }
    // After t, so that a short row does not also make the next row's t look missing.
    if (fields.size() != header.size()) {
      const int column = fields.size() > header.size()
                             ? fields[header.size()].column
                             : static_cast<int>(lines[i].size()) + 1;
      sink.add(line_no, column,
               fmt::format("{} fields, but the header has {}", fields.size(), header.size()));
      continue;
    }
    std::fill(row.begin(), row.end(), 0.0);
    for (std::size_t c = 1; c < fields.size(); ++c) {
      std::string reason;
      auto v = parse_log_likelihood(fields[c].text, reason);
      if (!v) {
        const std::string name =
            column_label[c] >= 0 ? t.labels[static_cast<std::size_t>(column_label[c])].name
                                 : std::string(shown(header[c].text));
        sink.add(line_no, fields[c].column, fmt::format("{} (column '{}')", reason, name));
        continue;
      }
      if (column_label[c] >= 0) row[static_cast<std::size_t>(column_label[c])] = *v;
    }
    if (sink.empty()) e.values.insert(e.values.end(), row.begin(), row.end());
  }
  if (!sink.empty()) return result<evidence_table>::fail(sink.take());
  return result<evidence_table>::ok(std::move(e));
}

result<evidence_table> read_evidence_file(const std::filesystem::path& path, const tables& t) {
  auto text = read_file(path);
  if (!text) return result<evidence_table>::fail(text);
  return parse_evidence(*text, t);
}

std::string write_evidence(const tables& t, const evidence_table& e) {
  std::vector<std::size_t> level0;
  for (std::size_t l = 0; l < t.labels.size(); ++l)
    if (t.labels[l].level == 0) level0.push_back(l);
  std::string out = "t";
  for (std::size_t l : level0) {
    out += ',';
    out += t.labels[l].name;
  }
  out += '\n';
  for (std::int64_t s = 0; s < e.samples(); ++s) {
    out += fmt::format("{}", s);
    const auto row = e.row(s);
    for (std::size_t l : level0) {
      out += ',';
      out += fmt::format("{}", row[l]);
    }
    out += '\n';
  }
  return out;
}

bool evidence_table_source::evidence_at(std::int64_t t, std::span<double> out) {
  if (t < 0 || t >= e_.samples() || out.size() != e_.label_count) return false;
  const auto row = e_.row(t);
  std::copy(row.begin(), row.end(), out.begin());
  return true;
}

result<evidence_noise> parse_evidence_noise(std::string_view spec) {
  auto fail = [](std::string reason) { return result<evidence_noise>::fail(std::move(reason)); };
  evidence_noise n;
  std::set<std::string_view> given;
  for (const auto& f : split(spec)) {
    const auto eq = f.text.find('=');
    const std::string_view key = f.text.substr(0, eq);
    if (eq == std::string_view::npos || (key != "margin" && key != "sd")) {
      return fail(fmt::format("'{}' is not margin=M or sd=S (e.g. margin=2,sd=1)", shown(f.text)));
    }
    if (!given.insert(key).second) {
      return fail(fmt::format("'{}' is given twice", key));
    }
    const std::string_view value = f.text.substr(eq + 1);
    double v = 0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (value.empty() || ec != std::errc() || ptr != value.data() + value.size() ||
        !std::isfinite(v) || v < 0) {
      return fail(fmt::format("{} '{}' is not a finite number >= 0", key, shown(value)));
    }
    (key == "margin" ? n.margin : n.sd) = v;
  }
  return result<evidence_noise>::ok(n);
}

}  // namespace maherp::runtime
