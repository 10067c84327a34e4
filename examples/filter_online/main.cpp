// Steps the recursive filter sample by sample, as a robot's control loop would: binary tables
// loaded once, the filter built once (it allocates nothing after that), then one `step` per
// sample from an evidence source, printing the most probable label of every stream each second.
#include <cstdio>
#include <maherp/runtime/evidence.hpp>
#include <maherp/runtime/filter.hpp>
#include <maherp/runtime/tables_json.hpp>
#include <vector>

namespace rt = maherp::runtime;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: filter_online TABLES.bin EVIDENCE.csv\n");
    return 2;
  }
  // load_tables_file reads the binary encoding (`maherp compile --format binary`) or JSON.
  auto loaded = rt::load_tables_file(argv[1]);
  if (!loaded.value) {
    for (const auto& p : loaded.problems)
      std::fprintf(stderr, "filter_online: %s\n", rt::format_problem(argv[1], p).c_str());
    return loaded.io_error ? 2 : 1;
  }
  const rt::tables& t = *loaded.value;
  // Here the evidence comes from a file; a classifier would implement rt::evidence_source.
  auto read = rt::read_evidence_file(argv[2], t);
  if (!read) {
    for (const auto& p : read.problems)
      std::fprintf(stderr, "filter_online: %s\n", rt::format_problem(argv[2], p).c_str());
    return read.io_error ? 2 : 1;
  }
  rt::evidence_table_source source(std::move(*read));

  rt::filter f(t);
  std::printf("task %s: %s mode\n", t.task.c_str(), rt::filter_mode_name(f.mode()).data());
  const auto per_second = static_cast<std::int64_t>(1.0 / t.dt + 0.5);
  while (f.step(source)) {
    const std::int64_t now = f.samples_seen() - 1;
    if (now % per_second != 0) continue;
    std::printf("t = %6.2f s", static_cast<double>(now) * t.dt);
    for (std::size_t s = 0; s < t.streams.size(); ++s) {
      const auto post = f.label_posterior(static_cast<int>(s));
      std::size_t best = 0;
      for (std::size_t j = 1; j < post.size(); ++j)
        if (post[j] > post[best]) best = j;
      const double ended = f.stream_ended_probability(static_cast<int>(s));
      if (post.empty() || ended > post[best])
        std::printf("  %s: ended (%.2f)", t.streams[s].name.c_str(), ended);
      else
        std::printf("  %s: %s (%.2f)", t.streams[s].name.c_str(),
                    t.labels[static_cast<std::size_t>(t.streams[s].labels[best])].name.c_str(),
                    post[best]);
    }
    std::printf("\n");
  }
  std::printf("%lld samples, log p(X) = %.6g, %zu contradictions, %zu recognised intervals\n",
              static_cast<long long>(f.samples_seen()), f.log_evidence(), f.contradictions().size(),
              rt::map_segmentation(f).size());
  return 0;
}
