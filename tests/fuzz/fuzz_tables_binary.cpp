// libFuzzer target: the binary tables loader must reject any input with a message, never crash;
// tables it accepts encode back to the same bytes, load from their JSON form to the same tables
// (logs derived again), and sampling from them never crashes.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables_binary.hpp"
#include "maherp/runtime/tables_json.hpp"

namespace rt = maherp::runtime;

namespace {

void check(std::string_view bytes) {
  auto r = rt::load_tables_binary(bytes);
  // Exactly one of value and problem.
  if (r.value.has_value() == !r.problems.empty()) __builtin_trap();
  if (!r.value) return;
  if (rt::write_tables_binary(*r.value) != bytes) __builtin_trap();
  auto json = rt::load_tables(rt::write_tables(*r.value));
  if (!json.value) __builtin_trap();
  rt::tables relogged = *r.value;
  for (auto& l : relogged.labels) rt::derive_duration_logs(l.duration);
  if (!(*json.value == relogged)) __builtin_trap();
  rt::sample_options o;
  o.seed = bytes.size();
  o.duration = 200;
  o.search_budget = 2000;
  auto timeline = rt::sample_timeline(*r.value, o);
  auto file = rt::to_intervals_file(*r.value, timeline);
  if (!rt::validate_intervals(file).empty()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  // As given: the header checks (magic, version, size, checksum).
  check(input);
  // With the header's payload size and checksum made to agree with the bytes, so that mutations
  // reach the field decoder and the semantic checks instead of stopping at the checksum.
  if (size >= rt::tables_binary_header_size) {
    std::string fixed(input);
    std::memcpy(fixed.data(), rt::tables_binary_magic.data(), rt::tables_binary_magic.size());
    const std::string_view payload = std::string_view(fixed).substr(rt::tables_binary_header_size);
    const std::uint32_t version = rt::tables_binary_version, flags = 0;
    const std::uint64_t payload_size = payload.size();
    const std::uint64_t sum = rt::tables_binary_checksum(payload);
    std::memcpy(fixed.data() + 8, &version, 4);
    std::memcpy(fixed.data() + 12, &flags, 4);
    std::memcpy(fixed.data() + 16, &payload_size, 8);
    std::memcpy(fixed.data() + 24, &sum, 8);
    if (fixed != input) check(fixed);
  }
  return 0;
}
