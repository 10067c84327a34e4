// Loads a tables file written by `maherp compile` and prints its labels, streams and composites.
//
// The loader validates everything (sizes, indices, probabilities, hazards, converse symmetry) and
// says which field is wrong, so an application can trust the tables it gets back.
#include <cstdio>
#include <maherp/runtime/tables_json.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: load_tables TABLES.json\n");
    return 2;
  }
  auto loaded = maherp::runtime::load_tables_file(argv[1]);
  if (!loaded.value) {
    for (const auto& p : loaded.problems)
      std::fprintf(stderr, "load_tables: %s\n",
                   maherp::runtime::format_problem(argv[1], p).c_str());
    return loaded.io_error ? 2 : 1;
  }
  const maherp::runtime::tables& t = *loaded.value;
  std::printf("task %s: dt = %g s, %zu labels, %zu streams, %zu composites\n", t.task.c_str(), t.dt,
              t.labels.size(), t.streams.size(), t.composites.size());
  for (std::size_t i = 0; i < t.labels.size(); ++i) {
    const auto& l = t.labels[i];
    const auto& d = l.duration;
    // Mean duration in seconds: sum_d d p(d) dt.
    double mean = 0;
    for (std::size_t k = 0; k < d.size(); ++k) mean += (d.min + static_cast<double>(k)) * d.pmf[k];
    std::printf(
        "  %3zu %-16s level %d  %-12s  %5d..%-5d samples  mean %.3f s\n", i, l.name.c_str(),
        l.level,
        l.stream >= 0 ? t.streams[static_cast<std::size_t>(l.stream)].name.c_str() : "(composite)",
        d.min, d.max, mean * t.dt);
  }
  for (const auto& s : t.streams) {
    std::printf("stream %s:", s.name.c_str());
    for (std::size_t i = 0; i < s.labels.size(); ++i) {
      std::printf(" %s (start %.2f, end %.2f)",
                  t.labels[static_cast<std::size_t>(s.labels[i])].name.c_str(), s.initial[i],
                  s.end_probability(i));
    }
    std::printf("\n");
  }
  return 0;
}
