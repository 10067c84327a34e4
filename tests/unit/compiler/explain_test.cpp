// compiler::explain: what `maherp explain` shows, checked against the model and the Allen rules.
#include "maherp/compiler/explain.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "maherp/compiler/check.hpp"

namespace c = maherp::compiler;
namespace g = maherp::grammar;
namespace allen = maherp::compiler::allen;

namespace {

struct checked {
  g::source_manager sources;
  g::diagnostic_sink sink;
  std::optional<c::model> m;
};

std::unique_ptr<checked> handover() {
  auto r = std::make_unique<checked>();
  std::ifstream in(std::string(MAHERP_SOURCE_DIR) + "/tasks/handover.task");
  std::stringstream text;
  text << in.rdbuf();
  const auto& src = r->sources.add("handover.task", text.str());
  c::check_options opts;
  opts.task_dir = std::string(MAHERP_SOURCE_DIR) + "/tasks";
  r->m = c::parse_and_check(src, r->sink, opts).checked;
  return r;
}

std::size_t slot_index(const c::composite_explanation& e, const std::string& name) {
  for (std::size_t i = 0; i < e.slots.size(); ++i)
    if (e.slots[i].name == name) return i;
  ADD_FAILURE() << "no slot " << name;
  return 0;
}

TEST(explain, lists_every_composite_of_the_model_in_order) {
  auto r = handover();
  ASSERT_TRUE(r->m);
  auto x = c::explain(*r->m, r->sources.get(0));
  ASSERT_TRUE(x.value) << x.error;
  EXPECT_EQ(x.value->task, r->m->task);
  EXPECT_EQ(x.value->dt, r->m->dt);
  ASSERT_EQ(x.value->composites.size(), r->m->composites.size());
  for (std::size_t i = 0; i < r->m->composites.size(); ++i) {
    EXPECT_EQ(x.value->composites[i].name, r->m->composites[i].name);
  }
}

TEST(explain, one_composite_relations_implications_and_witness) {
  auto r = handover();
  ASSERT_TRUE(r->m);
  auto x = c::explain(*r->m, r->sources.get(0), "hand_over");
  ASSERT_TRUE(x.value) << x.error;
  ASSERT_EQ(x.value->composites.size(), 1u);
  const auto& e = x.value->composites[0];
  ASSERT_EQ(e.slots.size(), 4u);
  EXPECT_EQ(e.slots[0].name, "r");
  EXPECT_EQ(e.slots[0].labels, std::vector<std::string>{"reach_object"});
  EXPECT_TRUE(e.consistent);
  ASSERT_EQ(e.relations.size(), 16u);
  const auto ri = slot_index(e, "r"), gi = slot_index(e, "g"), pi = slot_index(e, "p"),
             xi = slot_index(e, "x");
  // Written: r before g, g before p, p meets x. Composition gives r before p, r before x,
  // g before x (before ∘ before = before; before ∘ meets = before).
  EXPECT_EQ(e.at(ri, gi), allen::relation(allen::basic::before));
  EXPECT_EQ(e.at(pi, xi), allen::relation(allen::basic::meets));
  EXPECT_EQ(e.at(ri, pi), allen::relation(allen::basic::before));
  EXPECT_EQ(e.at(ri, xi), allen::relation(allen::basic::before));
  EXPECT_EQ(e.at(gi, xi), allen::relation(allen::basic::before));
  EXPECT_EQ(e.at(xi, pi), allen::relation(allen::basic::met_by));
  bool r_before_p = false;
  for (const auto& im : e.implied) {
    EXPECT_LT(im.from, im.to);
    EXPECT_TRUE(im.written.includes(im.closed));
    EXPECT_NE(im.written, im.closed);
    if (im.from == ri && im.to == pi)
      r_before_p = im.closed == allen::relation(allen::basic::before);
  }
  EXPECT_TRUE(r_before_p);

  // The witness is a scenario of the network: every pair's relation in it is allowed.
  ASSERT_EQ(e.witness.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(e.witness[i].slot, e.slots[i].name);
    EXPECT_EQ(e.witness[i].label, e.slots[i].labels.front());  // one alternative each
    EXPECT_LT(e.witness[i].start, e.witness[i].end);
    for (std::size_t j = 0; j < 4; ++j) {
      if (i == j) continue;
      const auto& a = e.witness[i];
      const auto& b = e.witness[j];
      EXPECT_TRUE(e.at(i, j).contains(allen::relation_between(a.start, a.end, b.start, b.end)))
          << i << " " << j;
    }
  }
  ASSERT_EQ(e.witness_relations.size(), 3u);
  for (std::size_t i = 0; i + 1 < 4; ++i) {
    EXPECT_EQ(e.witness_relations[i].allowed, e.at(i, i + 1));
    EXPECT_TRUE(e.witness_relations[i].allowed.contains(e.witness_relations[i].scenario));
  }
  // p meets x: the witness puts x's start at p's end.
  EXPECT_EQ(e.witness[xi].start, e.witness[pi].end);
  // `duration within [2 s, 12 s]` bounds the hull.
  ASSERT_TRUE(e.hull_max);
  EXPECT_LE(e.hull_min, *e.hull_max);
  EXPECT_LE(static_cast<double>(*e.hull_max) * x.value->dt, 12.0 + 1e-9);
  EXPECT_GE(static_cast<double>(e.hull_min) * x.value->dt, 2.0 - 1e-9);
}

TEST(explain, an_unknown_composite_is_an_error_naming_the_known_ones) {
  auto r = handover();
  ASSERT_TRUE(r->m);
  auto x = c::explain(*r->m, r->sources.get(0), "nope");
  EXPECT_FALSE(x.value);
  EXPECT_NE(x.error.find("has no composite 'nope'"), std::string::npos) << x.error;
  EXPECT_NE(x.error.find("hand_over"), std::string::npos) << x.error;
}

}  // namespace
