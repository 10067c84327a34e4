// Evidence for the filter: the `maherp.evidence` file format (evidence_file.hpp, in the tables
// library) and synthetic evidence drawn from a sampled truth (docs/filter.md, "Synthetic
// evidence").
#pragma once

#include <cstdint>

#include "maherp/runtime/evidence_file.hpp"
#include "maherp/runtime/filter.hpp"
#include "maherp/runtime/sampler.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

// Evidence for samples 0 .. samples-1 of a sampled truth (its level-0 segments), drawn with the
// noise model from a generator seeded by `seed` (the same seed gives the same values).
evidence_table synthetic_evidence(const tables& t, const sample_result& truth, std::int64_t samples,
                                  const evidence_noise& noise, std::uint64_t seed);

// A standard normal draw by the Box-Muller transform from two uniforms of the generator.
double standard_normal(random_source& rng);

}  // namespace maherp::runtime
