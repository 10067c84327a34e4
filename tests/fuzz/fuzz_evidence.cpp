// libFuzzer target: the evidence CSV reader must reject any input with located problems, never
// crash; evidence it accepts writes back to text that reads to the same table and writes again to
// the same bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "maherp/runtime/evidence.hpp"

namespace rt = maherp::runtime;

namespace {

// Streams hand (reach, grasp) and eye (look); a composite `take` on level 1, as in the seeds.
rt::tables make_tables() {
  rt::tables t;
  t.task = "fuzz";
  t.dt = 0.02;
  const char* names[] = {"reach", "grasp", "look", "take"};
  for (int i = 0; i < 4; ++i) {
    rt::label_table l;
    l.name = names[i];
    l.level = i == 3 ? 1 : 0;
    l.stream = i == 3 ? -1 : (i == 2 ? 1 : 0);
    l.composite = i == 3 ? 0 : -1;
    l.duration.pmf = {1.0};
    rt::derive_duration(l.duration);
    t.labels.push_back(l);
  }
  t.admissible.masks.assign(16, rt::all_relations);
  return t;
}

const rt::tables fuzz_tables = make_tables();

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  auto r = rt::parse_evidence(input, fuzz_tables);
  if (r.value.has_value() == !r.problems.empty()) __builtin_trap();
  for (const auto& p : r.problems) {
    if (p.reason.empty() || p.line < 0 || p.column < 0) __builtin_trap();
    if (p.line > 0 && static_cast<std::size_t>(p.line) > size + 2) __builtin_trap();
  }
  if (r.problems.size() > rt::evidence_max_problems) __builtin_trap();
  if (!r.value) return 0;
  const std::string text = rt::write_evidence(fuzz_tables, *r.value);
  auto back = rt::parse_evidence(text, fuzz_tables);
  if (!back.value) __builtin_trap();
  // Bitwise equality except that -0 and 0 compare equal: the writer keeps the sign anyway.
  if (!(*back.value == *r.value)) __builtin_trap();
  if (rt::write_evidence(fuzz_tables, *back.value) != text) __builtin_trap();
  return 0;
}
