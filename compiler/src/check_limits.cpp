// Pass: size limits on labels, streams and slots (runtime tables are dense in them).
#include <fmt/format.h>

#include "context.hpp"

namespace maherp::compiler::detail {

void check_limits(context& cx) {
  std::size_t labels = cx.m.labels.size();
  if (labels > max_labels) {
    cx.error("E0212", cx.task.name.where,
             fmt::format("task '{}' declares {} labels and composites; the limit is {} (runtime tables are dense in "
                         "the number of labels)",
                         cx.m.task, labels, max_labels));
    cx.too_large = true;
  }
  for (const auto& s : cx.m.streams) {
    if (s.labels.size() > max_labels_per_stream) {
      cx.error("E0213", s.where,
               fmt::format("stream '{}' has {} labels; the limit is {} per stream (its transition table is dense)",
                           s.name, s.labels.size(), max_labels_per_stream));
      cx.too_large = true;
    }
  }
  for (const auto& c : cx.m.composites) {
    if (c.slots.size() > max_slots) {
      cx.error("E0316", c.where,
               fmt::format("composite '{}' has {} slots; the limit is {}", c.name, c.slots.size(), max_slots));
      cx.too_large = true;
    }
  }
}

}  // namespace maherp::compiler::detail
