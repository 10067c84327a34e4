// libtorch: the Transformer forecaster and classifier of docs/models.md written with plain tensor
// operations (so that the tensors are exactly the model file's), their training loops, and
// reference inference without a KV cache.
#include "torch_backend.hpp"

#include <torch/torch.h>

#include <dlfcn.h>

#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <random>

#include "maherp/runtime/predictors.hpp"

namespace maherp::training {

namespace {

using torch::Tensor;

// libtorch's thread count does not reach the BLAS underneath it: Debian's OpenBLAS keeps its own
// pool (one thread per core), whose idle workers spin in sched_yield. On a loaded machine that
// cost as much system time as the training's own user time and let other processes starve the
// training threads, and it made the thread count of a run depend on the machine. The BLAS gets
// the same count as libtorch when it is OpenBLAS (found at run time, so another BLAS still works).
void set_threads(int threads) {
  torch::set_num_threads(threads);
  using setter = void (*)(int);
  if (auto f = reinterpret_cast<setter>(::dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(threads);
}
using runtime::model_file;

// The model's loss weighting: nullopt when the key is absent or names none.
std::optional<loss_weighting> file_loss_weighting(const model_file& m) {
  auto w = runtime::metadata_string(m, "loss_weighting");
  return w ? parse_loss_weighting(*w) : std::nullopt;
}

int meta_int(const model_file& m, const char* key) {
  auto v = runtime::metadata_integer(m, key, 0, 1 << 30);
  return v ? int(*v) : 0;
}

// The model's tensors by name, and the sizes and normalisation of its metadata.
struct params {
  std::map<std::string, Tensor> t;
  std::vector<std::string> order;
  int d = 0, heads = 0, layers = 0, channels = 0;
  bool second_difference = false;  // forecaster target (docs/models.md)
  Tensor label_delta_std;          // [L, C] with delta_scaling per_label, else undefined
  Tensor mean, inv_std, delta_std, inv_delta_std;

  const Tensor& operator[](const std::string& n) const { return t.at(n); }
  std::vector<Tensor> list() const {
    std::vector<Tensor> v;
    for (const auto& n : order) v.push_back(t.at(n));
    return v;
  }
};

Tensor from_values(const std::vector<float>& v, const std::vector<std::int64_t>& shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat32).clone();
}

Tensor double_vector(const std::vector<double>& v, bool inverse) {
  std::vector<float> f;
  for (double x : v) f.push_back(float(inverse ? 1.0 / x : x));
  return from_values(f, {std::int64_t(f.size())});
}

void read_meta(const model_file& m, params& p) {
  p.d = meta_int(m, "d_model");
  p.heads = meta_int(m, "heads");
  p.layers = meta_int(m, "layers");
  p.channels = int(runtime::metadata_string_list(m, "channels")->size());
  p.second_difference =
      runtime::forecaster_target(m) == runtime::forecast_target::second_difference;
  if (runtime::forecaster_delta_scaling(m) == runtime::delta_scaling::per_label) {
    auto s = *runtime::metadata_number_list(m, "normalisation_label_delta_std");
    p.label_delta_std = double_vector(s, false).reshape({std::int64_t(s.size()) / p.channels, p.channels});
  }
  auto mean = *runtime::metadata_number_list(m, "normalisation_mean");
  auto sd = *runtime::metadata_number_list(m, "normalisation_std");
  auto dsd = *runtime::metadata_number_list(m, "normalisation_delta_std");
  p.mean = double_vector(mean, false);
  p.inv_std = double_vector(sd, true);
  p.delta_std = double_vector(dsd, false);
  p.inv_delta_std = double_vector(dsd, true);
}

// Weights from the file (inference, parity).
params load_params(const model_file& m) {
  params p;
  read_meta(m, p);
  for (const auto& t : m.tensors) {
    p.t[t.name] = from_values(t.values, t.shape);
    p.order.push_back(t.name);
  }
  return p;
}

// Fresh weights for the architecture's tensor list: linear weights U(-1/sqrt(fan_in), ..),
// biases 0, norms 1 and 0, embeddings N(0, 0.02); seeded through torch::manual_seed. A forecaster
// with target second_difference starts with a zero output head: constant-velocity extrapolation.
params init_params(const model_file& m) {
  params p;
  read_meta(m, p);
  auto want = runtime::expected_tensors(m, "model");
  for (const auto& [name, shape] : *want.value) {
    Tensor v;
    auto ends = [&](std::string_view s) { return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0; };
    if (name.find("norm") != std::string::npos && ends(".weight")) v = torch::ones(shape);
    else if (ends(".bias")) v = torch::zeros(shape);
    else if (name == "position" || name == "label_embedding") v = torch::randn(shape) * 0.02;
    else if (ends(".weight")) {
      const double bound = 1.0 / std::sqrt(double(shape[1]));
      v = torch::rand(shape) * (2 * bound) - bound;
    } else v = torch::zeros(shape);  // residual_covariance, prior: set by the caller
    if (p.second_difference && name.rfind("output.", 0) == 0) v = torch::zeros(shape);
    p.t[name] = v.to(torch::kFloat32).set_requires_grad(name != "residual_covariance" && name != "prior");
    p.order.push_back(name);
  }
  return p;
}

void store_params(const params& p, model_file& m) {
  for (const auto& name : p.order) {
    if (name == "residual_covariance" || name == "prior") continue;
    Tensor c = p[name].detach().contiguous();
    std::vector<float> v(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    m.put(name, std::vector<std::int64_t>(c.sizes().begin(), c.sizes().end()), std::move(v));
  }
}

// The scale of one-step differences for each sequence of a batch with these labels, broadcast
// against [B, T, C]: delta_std, or each label's own with delta_scaling per_label.
Tensor delta_scale(const params& p, const Tensor& labels) {
  return p.label_delta_std.defined() ? p.label_delta_std.index_select(0, labels).unsqueeze(1) : p.delta_std;
}

// Features per token: (x - mean) / std and the one-step difference / delta_std (0 at token 0),
// or divided by `scale` (delta_scale) where given.
Tensor features(const params& p, const Tensor& x, bool divide_delta, const Tensor& scale = Tensor()) {
  Tensor z = (x - p.mean) * p.inv_std;
  Tensor diff = x.slice(1, 1) - x.slice(1, 0, x.size(1) - 1);
  Tensor dz = scale.defined() ? diff / scale : divide_delta ? diff / p.delta_std : diff * p.inv_delta_std;
  dz = torch::cat({torch::zeros({x.size(0), 1, x.size(2)}), dz}, 1);
  return torch::cat({z, dz}, 2);
}

// Pre-norm Transformer over feats [B, T, 2C]; extra [B, d] added to every token (or undefined).
Tensor encode(const params& p, const Tensor& feats, const Tensor& extra, bool causal) {
  const auto B = feats.size(0), T = feats.size(1);
  const int d = p.d, H = p.heads, hd = d / H;
  Tensor h = feats.matmul(p["input.weight"].t()) + p["input.bias"] + p["position"].slice(0, 0, T);
  if (extra.defined()) h = h + extra.unsqueeze(1);
  Tensor mask;
  if (causal) mask = torch::ones({T, T}, torch::kBool).triu(1);
  const double scale = 1.0 / std::sqrt(double(hd));
  for (int l = 0; l < p.layers; ++l) {
    const std::string q = "layers." + std::to_string(l) + ".";
    Tensor a = torch::layer_norm(h, {d}, p[q + "norm1.weight"], p[q + "norm1.bias"], 1e-5);
    Tensor qkv = a.matmul(p[q + "attention.qkv.weight"].t()) + p[q + "attention.qkv.bias"];
    auto parts = qkv.chunk(3, -1);
    auto heads = [&](const Tensor& x) { return x.reshape({B, T, H, hd}).transpose(1, 2); };
    Tensor Q = heads(parts[0]), K = heads(parts[1]), V = heads(parts[2]);
    Tensor s = Q.matmul(K.transpose(-2, -1)) * scale;
    if (causal) s = s.masked_fill(mask, -std::numeric_limits<float>::infinity());
    Tensor o = torch::softmax(s, -1).matmul(V).transpose(1, 2).reshape({B, T, d});
    h = h + o.matmul(p[q + "attention.out.weight"].t()) + p[q + "attention.out.bias"];
    a = torch::layer_norm(h, {d}, p[q + "norm2.weight"], p[q + "norm2.bias"], 1e-5);
    Tensor f = torch::relu(a.matmul(p[q + "ffn.in.weight"].t()) + p[q + "ffn.in.bias"]);
    h = h + f.matmul(p[q + "ffn.out.weight"].t()) + p[q + "ffn.out.bias"];
  }
  return torch::layer_norm(h, {d}, p["final_norm.weight"], p["final_norm.bias"], 1e-5);
}

// Teacher-forced forecaster loss on sequences x [B, W+P, C]: predicted normalised one-step
// differences at every token against the true ones (with target second_difference the head's
// output plus the token's own normalised difference). With a per-label weighting [L, C] (undefined
// for the global one), the residual of label l, channel j is multiplied by
// delta_std_j / s_{l,j}, i.e. it is the residual of the raw difference divided by s_{l,j}.
Tensor forecaster_loss(const params& p, const Tensor& x, const Tensor& labels, const Tensor& weight) {
  Tensor in = x.slice(1, 0, x.size(1) - 1);
  const Tensor scale = delta_scale(p, labels);
  Tensor feats = features(p, in, true, scale);
  Tensor h = encode(p, feats, p["label_embedding"].index_select(0, labels), true);
  Tensor y = h.matmul(p["output.weight"].t()) + p["output.bias"];
  if (p.second_difference) y = y + feats.slice(2, p.channels);
  Tensor target = (x.slice(1, 1) - in) / scale;
  if (!weight.defined()) return torch::mse_loss(y, target);
  return ((y - target) * weight.index_select(0, labels).unsqueeze(1)).square().mean();
}

Tensor classifier_logits(const params& p, const Tensor& x) {
  Tensor h = encode(p, features(p, x, false), Tensor(), false);
  return h.mean(1).matmul(p["head.weight"].t()) + p["head.bias"];
}

// Rows idx of a count x row_size float array as a tensor [n, shape...].
Tensor gather(const std::vector<float>& data, std::size_t row_size, const std::vector<std::size_t>& idx,
              std::vector<std::int64_t> shape) {
  std::vector<float> buf(idx.size() * row_size);
  for (std::size_t i = 0; i < idx.size(); ++i)
    std::copy_n(data.begin() + std::ptrdiff_t(idx[i] * row_size), row_size, buf.begin() + std::ptrdiff_t(i * row_size));
  shape.insert(shape.begin(), std::int64_t(idx.size()));
  return torch::from_blob(buf.data(), shape, torch::kFloat32).clone();
}

Tensor label_tensor(const std::vector<int>& labels, const std::vector<std::size_t>& idx) {
  std::vector<std::int64_t> v;
  for (auto i : idx) v.push_back(labels[i]);
  return torch::from_blob(v.data(), {std::int64_t(v.size())}, torch::kInt64).clone();
}

// The loop both kinds share: epochs of shuffled batches, Adam, gradient clipping, validation
// after each epoch, early stopping with the best weights kept.
// With `warm` (training from an --init model), the starting weights are the epoch-0 candidate:
// they are kept when no epoch lowers their validation loss.
template <class batch_loss, class validation_loss>
std::optional<std::string> fit(params& p, std::size_t batches_per_epoch, batch_loss&& loss_of_batch,
                               validation_loss&& val_loss, const train_options& o, train_report& report,
                               const detail::progress_hooks& hooks, const volatile bool* interrupted, bool warm = false) {
  torch::optim::Adam adam(p.list(), torch::optim::AdamOptions(o.learning_rate));
  auto set_rate = [&](int epoch, std::size_t b) {
    if (o.lr_schedule == lr_schedule::constant) return;
    const double rate = training::scheduled_learning_rate(o, epoch, b, batches_per_epoch);
    for (auto& g : adam.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(rate);
  };
  std::map<std::string, Tensor> best;
  double best_loss = std::numeric_limits<double>::infinity();
  int since_best = 0;
  if (warm) {
    torch::NoGradGuard ng;
    best_loss = report.initial_validation_loss = val_loss();
    report.best_epoch = 0;
    for (const auto& n : p.order) best[n] = p[n].detach().clone();
  }
  for (int epoch = 1; epoch <= o.epochs; ++epoch) {
    auto start = std::chrono::steady_clock::now();
    double sum = 0;
    for (std::size_t b = 0; b < batches_per_epoch; ++b) {
      if (interrupted && *interrupted) return std::string("interrupted");
      set_rate(epoch, b);
      adam.zero_grad();
      Tensor loss = loss_of_batch(epoch, b);
      loss.backward();
      torch::nn::utils::clip_grad_norm_(p.list(), 1.0);
      adam.step();
      sum += loss.item<double>();
      if (hooks.batch) hooks.batch(epoch, b + 1, batches_per_epoch, sum / double(b + 1));
    }
    epoch_record r;
    r.epoch = epoch;
    r.train_loss = sum / double(std::max<std::size_t>(batches_per_epoch, 1));
    {
      torch::NoGradGuard ng;
      r.validation_loss = val_loss();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.epochs.push_back(r);
    if (hooks.epoch) hooks.epoch(r);
    if (!std::isfinite(r.train_loss)) return std::string("the training loss is not finite (lower the learning rate)");
    if (r.validation_loss < best_loss) {
      best_loss = r.validation_loss;
      report.best_epoch = epoch;
      since_best = 0;
      for (const auto& n : p.order) best[n] = p[n].detach().clone();
    } else if (++since_best >= o.patience) {
      break;
    }
  }
  for (auto& [n, v] : best) p.t[n] = v;
  return std::nullopt;
}

}  // namespace

namespace detail {

std::optional<std::vector<float>> loss_weights(const model_file& m) {
  auto scale = runtime::metadata_number_list(m, "loss_delta_scale");
  auto dsd = runtime::metadata_number_list(m, "normalisation_delta_std");
  auto labels = runtime::metadata_string_list(m, "labels");
  if (!scale || !dsd || !labels || dsd->empty() || scale->size() != labels->size() * dsd->size()) return std::nullopt;
  const bool root = file_loss_weighting(m) == loss_weighting::sqrt_per_label;
  std::vector<float> w(scale->size());
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double s = (*scale)[i];
    if (!(s > 0)) return std::nullopt;
    const double factor = (*dsd)[i % dsd->size()] / s;
    w[i] = float(root ? std::sqrt(factor) : factor);
  }
  return w;
}

std::optional<std::string> fit_forecaster(model_file& m, const sequence_set& train, const sequence_set& validation,
                                          const train_options& o, train_report& report, const progress_hooks& hooks,
                                          const volatile bool* interrupted, const model_file* init) {
  set_threads(o.threads);
  torch::manual_seed(o.seed);
  params p = init_params(m);
  if (init)
    for (const auto& t : init->tensors)
      if (p.t.count(t.name) && t.name != "residual_covariance") p.t[t.name] = from_values(t.values, t.shape).set_requires_grad(true);
  Tensor weight;  // [L, C]: delta_std_j / s_{l,j} (or its square root)
  if (const auto weighting = file_loss_weighting(m);
      weighting && *weighting != loss_weighting::global) {
    auto w = loss_weights(m);
    if (!w) return std::string("the per-label loss weighting has no valid loss_delta_scale");
    weight = from_values(*w, {std::int64_t(w->size()) / p.channels, p.channels});
  }
  const std::size_t row = std::size_t(train.length) * train.channels;
  const std::vector<std::int64_t> shape{train.length, train.channels};
  std::mt19937_64 rng(o.seed);
  std::vector<std::size_t> order(train.count());
  std::iota(order.begin(), order.end(), 0);
  const std::size_t batches = (train.count() + std::size_t(o.batch) - 1) / std::size_t(o.batch);
  auto batch_loss = [&](int, std::size_t b) {
    if (b == 0) std::shuffle(order.begin(), order.end(), rng);
    std::vector<std::size_t> idx(order.begin() + std::ptrdiff_t(b * o.batch),
                                 order.begin() + std::ptrdiff_t(std::min(train.count(), (b + 1) * std::size_t(o.batch))));
    return forecaster_loss(p, gather(train.x, row, idx, shape), label_tensor(train.label, idx), weight);
  };
  auto val_loss = [&]() {
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t s = 0; s < validation.count(); s += std::size_t(o.batch)) {
      std::vector<std::size_t> idx;
      for (std::size_t i = s; i < std::min(validation.count(), s + std::size_t(o.batch)); ++i) idx.push_back(i);
      sum += forecaster_loss(p, gather(validation.x, row, idx, shape), label_tensor(validation.label, idx), weight).item<double>() *
             double(idx.size());
      n += idx.size();
    }
    return n ? sum / double(n) : 0.0;
  };
  if (auto e = fit(p, batches, batch_loss, val_loss, o, report, hooks, interrupted, init != nullptr)) return e;
  store_params(p, m);
  return std::nullopt;
}

std::optional<std::string> fit_classifier(model_file& m, const trajectory_set& train, const trajectory_set& validation,
                                          const train_options& o, train_report& report, const progress_hooks& hooks,
                                          const volatile bool* interrupted) {
  set_threads(o.threads);
  torch::manual_seed(o.seed);
  params p = init_params(m);
  const int T = train.samples, C = train.channels, n_window = o.classifier_window;
  const int max_length = meta_int(m, "max_length");
  const std::size_t row = std::size_t(T) * C;
  std::mt19937_64 rng(o.seed);
  // An epoch draws, per trajectory, T / stride windows: half sliding windows of the trained
  // length at random starts, half prefixes of random length (one length per batch).
  const std::size_t per_epoch = train.count() * std::size_t(std::max(1, T / o.stride));
  const std::size_t batches = (per_epoch + std::size_t(o.batch) - 1) / std::size_t(o.batch);
  auto cut = [&](const std::vector<float>& data, const std::vector<std::size_t>& idx, const std::vector<int>& starts, int n) {
    std::vector<float> buf(idx.size() * std::size_t(n) * C);
    for (std::size_t i = 0; i < idx.size(); ++i)
      std::copy_n(data.begin() + std::ptrdiff_t(idx[i] * row + std::size_t(starts[i]) * C), std::size_t(n) * C,
                  buf.begin() + std::ptrdiff_t(i * std::size_t(n) * C));
    return torch::from_blob(buf.data(), {std::int64_t(idx.size()), n, C}, torch::kFloat32).clone();
  };
  auto batch_loss = [&](int, std::size_t) {
    std::uniform_int_distribution<std::size_t> pick(0, train.count() - 1);
    std::vector<std::size_t> idx(std::size_t(o.batch));
    for (auto& i : idx) i = pick(rng);
    std::vector<int> starts(idx.size(), 0);
    int n = n_window;
    if (std::uniform_int_distribution<int>(0, 1)(rng) == 0) {
      std::uniform_int_distribution<int> start(0, T - n_window);
      for (auto& s : starts) s = start(rng);
    } else {
      n = std::uniform_int_distribution<int>(std::min(n_window, max_length), std::min(T, max_length))(rng);
    }
    return torch::cross_entropy_loss(classifier_logits(p, cut(train.x, idx, starts, n)), label_tensor(train.label, idx));
  };
  auto val_loss = [&]() {
    // Fixed windows: sliding windows every 20 samples and prefixes of 50, 100, ... samples.
    double sum = 0;
    std::size_t count = 0;
    std::vector<std::size_t> all(validation.count());
    std::iota(all.begin(), all.end(), 0);
    if (all.empty()) return 0.0;
    auto add = [&](int n, int start) {
      std::vector<int> starts(all.size(), start);
      Tensor l = torch::cross_entropy_loss(classifier_logits(p, cut(validation.x, all, starts, n)), label_tensor(validation.label, all));
      sum += l.item<double>();
      ++count;
    };
    for (int s = 0; s + n_window <= T; s += 20) add(n_window, s);
    for (int n = 50; n <= std::min(T, max_length); n += 50) add(n, 0);
    return sum / double(count);
  };
  if (auto e = fit(p, batches, batch_loss, val_loss, o, report, hooks, interrupted)) return e;
  store_params(p, m);
  return std::nullopt;
}

}  // namespace detail

void set_torch_threads(int threads) { set_threads(threads); }

double scheduled_learning_rate(const train_options& o, int epoch, std::size_t batch, std::size_t batches_per_epoch) {
  const double planned = double(o.epochs) * double(batches_per_epoch);
  if (o.lr_schedule != lr_schedule::cosine || planned <= 0) return o.learning_rate;
  const double k = double(epoch - 1) * double(batches_per_epoch) + double(batch);
  return o.learning_rate * 0.5 * (1.0 + std::cos(std::numbers::pi * k / planned));
}

struct torch_model::impl {
  params p;
  std::string architecture;
};

torch_model::torch_model(const model_file& m) : impl_(new impl{load_params(m), *runtime::metadata_string(m, "architecture")}) {}
torch_model::~torch_model() { delete impl_; }

std::vector<float> torch_model::forecast(std::span<const float> history, int label, int steps) {
  torch::NoGradGuard ng;
  const params& p = impl_->p;
  const int C = p.channels, W = int(history.size()) / C;
  Tensor x = torch::from_blob(const_cast<float*>(history.data()), {1, W, C}, torch::kFloat32).clone();
  const Tensor scale = delta_scale(p, torch::tensor({std::int64_t(label)}, torch::kInt64)).reshape({1, C});
  Tensor feats = features(p, x, true, scale);
  Tensor emb = p["label_embedding"].slice(0, label, label + 1);
  Tensor last = x.select(1, W - 1).clone();  // [1, C]
  std::vector<float> out;
  for (int s = 0; s < steps; ++s) {
    Tensor h = encode(p, feats, emb, true);
    Tensor y = h.select(1, h.size(1) - 1).matmul(p["output.weight"].t()) + p["output.bias"];  // [1, C]
    if (p.second_difference) y = y + feats.select(1, feats.size(1) - 1).slice(1, C);
    last = last + y * scale;
    for (int j = 0; j < C; ++j) out.push_back(last[0][j].item<float>());
    Tensor token = torch::cat({(last - p.mean) * p.inv_std, y}, 1).unsqueeze(1);
    feats = torch::cat({feats, token}, 1);
  }
  return out;
}

std::vector<float> torch_model::classify(std::span<const float> window) {
  torch::NoGradGuard ng;
  const params& p = impl_->p;
  const int C = p.channels, n = int(window.size()) / C;
  Tensor x = torch::from_blob(const_cast<float*>(window.data()), {1, n, C}, torch::kFloat32).clone();
  Tensor prob = torch::softmax(classifier_logits(p, x), -1).contiguous();
  return std::vector<float>(prob.data_ptr<float>(), prob.data_ptr<float>() + prob.numel());
}

std::vector<float> torch_forecast(const model_file& m, std::span<const float> history, int label, int steps) {
  return torch_model(m).forecast(history, label, steps);
}
std::vector<float> torch_classify(const model_file& m, std::span<const float> window) {
  return torch_model(m).classify(window);
}

}  // namespace maherp::training
