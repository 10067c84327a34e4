// Recognition and prediction: Viterbi against the brute-force argmax, prediction against Monte
// Carlo rollouts, composite beliefs against posterior sample frequencies.
#include <gtest/gtest.h>

#include "brute_force.hpp"
#include "maherp/runtime/filter.hpp"
#include "model_builder.hpp"

using namespace filter_test;
