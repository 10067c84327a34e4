// MAHERP_NO_COVERAGE: leaves a function out of the fuzzing builds' coverage instrumentation.
#pragma once

// For numeric kernels whose branches are the same at every call: under libFuzzer
// (-fsanitize=fuzzer) every comparison in them is a hook call that tells the fuzzer nothing. The
// sanitizers still check them; other compilers and builds see no attribute.
#if defined(__clang__) && defined(__has_attribute)
#if __has_attribute(no_sanitize) && __clang_major__ >= 13
#define MAHERP_NO_COVERAGE __attribute__((no_sanitize("coverage")))
#endif
#endif
#ifndef MAHERP_NO_COVERAGE
#define MAHERP_NO_COVERAGE
#endif
