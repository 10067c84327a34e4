// `maherp render`: draws the timeline chart of an intervals file to a PNG.
#include <charconv>
#include <cmath>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "maherp/runtime/atomic_file.hpp"
#include "maherp/runtime/intervals.hpp"
#include "maherp/timeline/timeline.hpp"

namespace maherp::cli {
namespace {

constexpr std::string_view render_help =
    R"(usage: maherp render INTERVALS.json -o OUT.png [options]

Draws the timeline chart of an intervals file (maherp.intervals, version 1): one lane per
(level, stream), level 0 at the bottom, tracks side by side with mismatch marks, belief strips,
a time axis in seconds and a legend. Long recordings wrap into rows.

options:
  -o, --output FILE      the PNG to write (required; written atomically)
  -w, --width W          image width in pixels (default 1600, 320..20000)
  --from T               first second shown (default 0); T may end in s, ms or min
  --to T                 last second shown (default: the end of the data)
  --row-seconds S        duration of one row when wrapping (default: automatic)
  --no-wrap              draw everything in one row
  --tracks A,B           the tracks to draw, in this order (default: all)
  --title TEXT           the chart's title (default: task and track names)
  --no-beliefs           leave out the belief strips
  --no-legend            leave out the legend
  -h, --help             this help

exit status: 0 written, 1 the intervals file has errors (each printed with its location) or
the chart cannot be drawn (e.g. taller than 20000 px), 2 bad usage or unreadable file.
)";

int run_render(std::span<const std::string_view> argv, io& io) {
  args a;
  a.flag("help", "h")
      .output_option()
      .option("width", "w")
      .option("from")
      .option("to")
      .option("row-seconds")
      .flag("no-wrap")
      .option("tracks")
      .option("title")
      .flag("no-beliefs")
      .flag("no-legend");
  a.parse(argv);
  if (a.has("help")) {
    io.out << render_help;
    return exit_ok;
  }
  if (a.positional().size() != 1) {
    throw usage_error{a.positional().empty() ? "expected one intervals file"
                                             : "expected one intervals file, got " +
                                                   std::to_string(a.positional().size())};
  }
  auto output = a.output();
  if (!output || output->empty()) throw usage_error{"missing '-o OUT.png'"};

  timeline::render_options options;
  if (auto w = a.integer("width", timeline::min_image_width, timeline::max_image_side)) {
    options.width = static_cast<int>(*w);
  }
  options.from = a.seconds("from");
  options.to = a.seconds("to");
  if (options.from && options.to && !(*options.to > *options.from)) {
    throw usage_error{"'--to' must be after '--from'"};
  }
  if (auto v = a.seconds("row-seconds")) {
    if (!(*v > 0))
      throw usage_error{"--row-seconds: must be a positive time, not '" + *a.value("row-seconds") +
                        "'"};
    options.row_seconds = v;
  }
  if (a.has("no-wrap")) {
    if (options.row_seconds)
      throw usage_error{"'--no-wrap' and '--row-seconds' exclude each other"};
    options.wrap = false;
  }
  if (auto v = a.list("tracks")) options.tracks = std::move(*v);
  if (auto v = a.value("title")) options.title = *v;
  options.beliefs = !a.has("no-beliefs");
  options.legend = !a.has("no-legend");

  const std::string& input = a.positional()[0];
  const auto read = runtime::read_intervals_file(input);
  if (!read) return report_problems(io, input, read);

  auto png = timeline::render_timeline(*read, options);
  if (!png) {
    io.err << "maherp render: " << input << ": " << png.error() << "\n";
    return exit_input_errors;
  }
  if (auto err = runtime::write_file_atomically(*output, *png)) {
    io.err << "maherp render: " << *err << "\n";
    return exit_usage;
  }
  return exit_ok;
}

const registrar reg{{"render", "draw the timeline chart of an intervals file", &run_render}};

}  // namespace
}  // namespace maherp::cli
