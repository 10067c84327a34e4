// The model's Allen factor psi read from the tables by basic relation, for the filter and the
// sampler (the tables number the relations as allen::basic does).
#pragma once

#include "maherp/allen/relation.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime::filter_detail {

// psi(a, b, k): the plausibility factor of the basic relation k from label a to label b.
inline double psi(const tables& t, int a, int b, allen::basic k) {
  return t.plausibility(a, b, static_cast<int>(k));
}

}  // namespace maherp::runtime::filter_detail
