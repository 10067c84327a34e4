// libFuzzer target: the tables loader must reject any input with a message, never crash; tables
// it accepts write and load back to themselves, and sampling from them never crashes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  auto r = maherp::runtime::load_tables(text);
  // Exactly one of value and problem.
  if (r.value.has_value() == !r.problems.empty()) __builtin_trap();
  if (r.value) {
    auto again = maherp::runtime::load_tables(maherp::runtime::write_tables(*r.value));
    if (!again.value || !(*again.value == *r.value)) __builtin_trap();
    maherp::runtime::sample_options o;
    o.seed = size;
    o.duration = 200;
    o.search_budget = 2000;
    auto timeline = maherp::runtime::sample_timeline(*r.value, o);
    auto file = maherp::runtime::to_intervals_file(*r.value, timeline);
    if (!maherp::runtime::validate_intervals(file).empty()) __builtin_trap();
  }
  return 0;
}
