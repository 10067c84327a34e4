// Loads the predictor files a task's `predictors` block binds (runtime tables) and checks them
// against the tables: every bound label known to the model, W and P as written, channels equal to
// the task's observation channels. Yields the evidence bindings the evidence sources take.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "maherp/runtime/predictor_evidence.hpp"
#include "maherp/runtime/predictors.hpp"
#include "maherp/runtime/tables.hpp"

namespace maherp::runtime {

struct bound_forecaster {
  std::string path;
  std::unique_ptr<forecaster> model;
  std::vector<evidence_binding> bindings;  // table label -> model label, for every bound label
};

struct bound_classifier {
  std::string path;
  std::unique_ptr<classifier> model;
  std::vector<evidence_binding> bindings;
};

struct bound_predictors {
  std::vector<bound_forecaster> forecasters;  // motion predictors, in the tables' order
  std::vector<bound_classifier> classifiers;
};

// Loads every predictor of `t.predictors` (paths as resolved by the compiler) and checks it; the
// first problem is reported as a message naming the file and the label, channel or size.
result<bound_predictors> load_bound_predictors(const tables& t);

}  // namespace maherp::runtime
