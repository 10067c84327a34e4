// Inference and evidence allocate nothing after construction: malloc and friends are wrapped
// (glibc's __libc_* entry points) and counted while a forecast, classification or evidence step runs.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstddef>

#include "helpers.hpp"
#include "maherp/runtime/predictor_evidence.hpp"
#include "maherp/runtime/predictors.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define MAHERP_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MAHERP_COUNT_ALLOCATIONS 0
#endif
#endif
#ifndef MAHERP_COUNT_ALLOCATIONS
#define MAHERP_COUNT_ALLOCATIONS 1
#endif

namespace {
bool counting = false;
std::size_t allocations = 0;
}  // namespace

#if MAHERP_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
void* malloc(std::size_t n) {
  if (counting) ++allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t s) {
  if (counting) ++allocations;
  return __libc_calloc(n, s);
}
void* realloc(void* p, std::size_t n) {
  if (counting) ++allocations;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) {
  if (counting) ++allocations;
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  if (counting) ++allocations;
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  if (counting) ++allocations;
  *p = __libc_memalign(a, n);
  return *p ? 0 : ENOMEM;
}
}
#endif

namespace {

using namespace maherp::runtime;

struct count_scope {
  count_scope() {
    allocations = 0;
    counting = true;
  }
  ~count_scope() { counting = false; }
};

TEST(Allocation, CounterSeesAllocations) {
  if (!MAHERP_COUNT_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer";
  std::size_t seen;
  {
    count_scope c;
    auto* v = new std::vector<float>(100);
    delete v;
    seen = allocations;
  }
  EXPECT_GE(seen, 2u);
}

TEST(Allocation, ForecastClassifyAndEvidenceAllocateNothing) {
  if (!MAHERP_COUNT_ALLOCATIONS) GTEST_SKIP() << "not counted under AddressSanitizer";
  auto fm = maherp::test::transformer_meta(transformer_forecaster_name, 3, 16, 4, 2, 32, 100, 50);
  maherp::test::fill_random(fm, 1, 0.1f);
  auto f = make_forecaster(fm, "f");
  ASSERT_TRUE(f) << f.error();
  auto cm = maherp::test::transformer_meta(transformer_classifier_name, 3, 16, 4, 2, 32, 10, 251);
  maherp::test::fill_random(cm, 2, 0.1f);
  auto c = make_classifier(cm, "c");
  ASSERT_TRUE(c) << c.error();
  std::vector<float> history(300, 0.1f), out(150), window(30, 0.2f), prefix(251 * 3, 0.3f), p(3);
  dynamics_evidence de(**f.value, 4, {{0, 0}, {2, 1}, {3, 2}});
  classifier_evidence ce(**c.value, 4, {{0, 0}, {1, 1}, {3, 2}}, 10, false);
  std::vector<double> x(3, 0.0), ev(4);
  for (int t = 0; t < 100; ++t) {
    x[0] = 0.01 * t;
    de.observe(x);
    ce.observe(x);
  }
  std::size_t seen;
  {
    count_scope scope;
    EXPECT_FALSE((*f.value)->forecast(history, 1, out));
    EXPECT_FALSE((*c.value)->classify(window, p));
    EXPECT_FALSE((*c.value)->classify(prefix, p));
    de.observe(x);
    ce.observe(x);
    EXPECT_TRUE(de.evidence_at(100, ev));
    EXPECT_TRUE(ce.evidence_at(100, ev));
    seen = allocations;
  }
  EXPECT_EQ(seen, 0u);
}

}  // namespace
