// libFuzzer target: the model-file reader and the predictor builders must reject any input with a
// message, never crash; accepted files encode and decode back to the same tensors, and predictors
// they build run a forecast or classification without crashing.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "maherp/runtime/model_file.hpp"
#include "maherp/runtime/predictors.hpp"

namespace rt = maherp::runtime;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto r = rt::decode_model_file(bytes, "fuzz");
  if (r.value.has_value() == !r.error().empty()) __builtin_trap();
  if (!r) return 0;
  auto again = rt::decode_model_file(rt::encode_model_file(*r.value), "again");
  if (!again || again.value->metadata != r.value->metadata || again.value->tensors.size() != r.value->tensors.size())
    __builtin_trap();
  for (std::size_t i = 0; i < r.value->tensors.size(); ++i)
    if (again.value->tensors[i].values != r.value->tensors[i].values) __builtin_trap();
  if (auto f = rt::make_forecaster(*r.value, "fuzz")) {
    const auto& info = (*f.value)->info();
    const std::size_t C = info.channels.size();
    if (std::size_t(info.window) * C <= 1u << 16 && std::size_t(info.horizon) * C <= 1u << 16) {
      std::vector<float> h(std::size_t(info.window) * C, 0.25f), out(std::size_t(info.horizon) * C);
      if ((*f.value)->forecast(h, 0, out)) __builtin_trap();
    }
  } else if (f.error().empty()) {
    __builtin_trap();
  }
  if (auto c = rt::make_classifier(*r.value, "fuzz")) {
    const auto& info = (*c.value)->info();
    std::vector<float> w(std::size_t(info.window) * info.channels.size(), 0.5f), p(info.labels.size());
    if ((*c.value)->classify(w, p)) __builtin_trap();
  }
  return 0;
}
