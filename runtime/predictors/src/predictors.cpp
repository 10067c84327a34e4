// Predictor architectures (Transformer forecaster and classifier, constant velocity, DCT ridge):
// metadata and tensor checks, and Eigen inference in buffers sized at load (docs/models.md).
#include "maherp/runtime/predictors.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace maherp::runtime {

namespace {

using mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using cmap = Eigen::Map<const mat>;
using crow = Eigen::Map<const Eigen::RowVectorXf>;
using tensor_list = std::vector<std::pair<std::string, std::vector<std::int64_t>>>;

constexpr std::array<architecture_info, 4> registry{{
    {transformer_forecaster_name, model_kind::forecaster,
     "label-conditioned autoregressive Transformer decoder (causal attention, KV cache)"},
    {transformer_classifier_name, model_kind::classifier,
     "Transformer encoder over a window or prefix, mean-pooled, softmax over the classes"},
    {constant_velocity_name, model_kind::forecaster,
     "constant-velocity extrapolation of the last two samples (no weights)"},
    {dct_ridge_name, model_kind::forecaster,
     "per-label ridge regression from a DCT basis of the window to the next P samples"},
}};

constexpr float layer_norm_eps = 1e-5f;

// The metadata every predictor needs, parsed; errors name the key.
struct common_meta {
  predictor_info info;
  int d_model = 0, heads = 0, layers = 0, ffn = 0, basis = 0;
  std::vector<double> mean, std_dev, delta_std;
  bool second_difference = false;  // transformer_forecaster: metadata target (docs/models.md)
  // transformer_forecaster with delta_scaling per_label: each label's scale of one-step
  // differences, L x C row-major (empty: every label uses delta_std)
  std::vector<double> label_delta_std;
};

std::string meta_error(std::string_view source, std::string_view key, std::string_view what) {
  return std::string(source) + ": metadata '" + std::string(key) + "' " + std::string(what);
}

// Parses what the architecture needs from the metadata into `c`, or returns a sentence.
std::optional<std::string> parse_meta(const model_file& m, std::string_view source, common_meta& c) {
  auto arch = metadata_string(m, "architecture");
  if (!arch) return meta_error(source, "architecture", "is missing");
  const architecture_info* a = find_architecture(*arch);
  if (!a) {
    std::string names;
    for (const auto& r : registry) names += (names.empty() ? "" : ", ") + std::string(r.name);
    return meta_error(source, "architecture", "names '" + *arch + "', which is not one of " + names);
  }
  c.info.architecture = *arch;
  c.info.kind = a->kind;
  auto labels = metadata_string_list(m, "labels");
  if (!labels || labels->empty() || labels->size() > 1000)
    return meta_error(source, "labels", "must be a JSON list of 1 to 1000 label names");
  c.info.labels = *labels;
  for (std::size_t i = 0; i < labels->size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if ((*labels)[i] == (*labels)[j]) return meta_error(source, "labels", "names '" + (*labels)[i] + "' twice");
  auto channels = metadata_string_list(m, "channels");
  if (!channels || channels->empty() || channels->size() > 64)
    return meta_error(source, "channels", "must be a JSON list of 1 to 64 channel names");
  c.info.channels = *channels;
  const auto C = channels->size();
  const bool forecaster = a->kind == model_kind::forecaster;
  auto window = metadata_integer(m, "window", arch == constant_velocity_name ? 2 : 1, 4096);
  if (!window) return meta_error(source, "window", "must be a whole number in [1, 4096] (2 or more for constant_velocity)");
  c.info.window = int(*window);
  if (forecaster) {
    auto horizon = metadata_integer(m, "horizon", 1, 4096);
    if (!horizon) return meta_error(source, "horizon", "must be a whole number in [1, 4096]");
    c.info.horizon = int(*horizon);
    // The attention buffers are (W + P - 1)^2 floats: bounded so that no file asks for gigabytes.
    if (c.info.window + c.info.horizon > 4097) return meta_error(source, "horizon", "makes W + P longer than 4097 samples");
    c.info.max_length = c.info.window;
  }
  const bool transformer = *arch == transformer_forecaster_name || *arch == transformer_classifier_name;
  if (transformer) {
    struct hp { const char* key; int lo, hi; int* dst; };
    for (hp h : {hp{"d_model", 1, 1024, &c.d_model}, hp{"heads", 1, 64, &c.heads}, hp{"layers", 1, 16, &c.layers},
                 hp{"ffn", 1, 8192, &c.ffn}}) {
      auto v = metadata_integer(m, h.key, h.lo, h.hi);
      if (!v) return meta_error(source, h.key, "must be a whole number in [" + std::to_string(h.lo) + ", " + std::to_string(h.hi) + "]");
      *h.dst = int(*v);
    }
    if (c.d_model % c.heads != 0) return meta_error(source, "heads", "must divide d_model");
    for (auto [key, dst] : {std::pair{"normalisation_mean", &c.mean}, std::pair{"normalisation_std", &c.std_dev},
                            std::pair{"normalisation_delta_std", &c.delta_std}}) {
      auto v = metadata_number_list(m, key);
      if (!v || v->size() != C) return meta_error(source, key, "must be a JSON list of one finite number per channel");
      *dst = *v;
    }
    for (auto [key, v] : {std::pair{"normalisation_std", &c.std_dev}, std::pair{"normalisation_delta_std", &c.delta_std}})
      for (double x : *v)
        if (!(x > 0)) return meta_error(source, key, "must be positive");
  }
  if (*arch == transformer_forecaster_name) {
    auto target = forecaster_target(m);
    if (!target) return meta_error(source, "target", "must be \"difference\" or \"second_difference\" (or absent: difference)");
    c.second_difference = *target == forecast_target::second_difference;
    auto scaling = forecaster_delta_scaling(m);
    if (!scaling)
      return meta_error(source, "delta_scaling", "must be \"global\" or \"per_label\" (or absent: global)");
    if (*scaling == delta_scaling::per_label) {
      auto v = metadata_number_list(m, "normalisation_label_delta_std");
      if (!v || v->size() != c.info.labels.size() * C)
        return meta_error(source, "normalisation_label_delta_std",
                          "must be a JSON list of one finite number per label and channel (" +
                              std::to_string(c.info.labels.size() * C) + ")");
      for (double x : *v)
        if (!(x > 0)) return meta_error(source, "normalisation_label_delta_std", "must be positive");
      c.label_delta_std = *v;
    }
  }
  if (*arch == transformer_classifier_name) {
    auto ml = metadata_integer(m, "max_length", 1, 4096);
    if (!ml) return meta_error(source, "max_length", "must be a whole number in [1, 4096]");
    c.info.max_length = int(*ml);
    if (c.info.window > c.info.max_length) return meta_error(source, "window", "must not exceed max_length");
  }
  if (*arch == dct_ridge_name) {
    auto k = metadata_integer(m, "basis", 1, c.info.window);
    if (!k) return meta_error(source, "basis", "must be a whole number in [1, window]");
    c.basis = int(*k);
  }
  return std::nullopt;
}

tensor_list tensors_for(const common_meta& c) {
  const std::int64_t C = std::int64_t(c.info.channels.size()), L = std::int64_t(c.info.labels.size());
  const std::int64_t d = c.d_model, F = c.ffn, W = c.info.window, P = c.info.horizon;
  tensor_list t;
  const std::string& a = c.info.architecture;
  auto transformer_body = [&](std::int64_t positions) {
    t.push_back({"input.weight", {d, 2 * C}});
    t.push_back({"input.bias", {d}});
    t.push_back({"position", {positions, d}});
    for (int i = 0; i < c.layers; ++i) {
      std::string p = "layers." + std::to_string(i) + ".";
      t.push_back({p + "norm1.weight", {d}});
      t.push_back({p + "norm1.bias", {d}});
      t.push_back({p + "attention.qkv.weight", {3 * d, d}});
      t.push_back({p + "attention.qkv.bias", {3 * d}});
      t.push_back({p + "attention.out.weight", {d, d}});
      t.push_back({p + "attention.out.bias", {d}});
      t.push_back({p + "norm2.weight", {d}});
      t.push_back({p + "norm2.bias", {d}});
      t.push_back({p + "ffn.in.weight", {F, d}});
      t.push_back({p + "ffn.in.bias", {F}});
      t.push_back({p + "ffn.out.weight", {d, F}});
      t.push_back({p + "ffn.out.bias", {d}});
    }
    t.push_back({"final_norm.weight", {d}});
    t.push_back({"final_norm.bias", {d}});
  };
  if (a == transformer_forecaster_name) {
    transformer_body(W + P - 1);
    t.push_back({"label_embedding", {L, d}});
    t.push_back({"output.weight", {C, d}});
    t.push_back({"output.bias", {C}});
  } else if (a == transformer_classifier_name) {
    transformer_body(c.info.max_length);
    t.push_back({"head.weight", {L, d}});
    t.push_back({"head.bias", {L}});
    t.push_back({"prior", {L}});
  } else if (a == dct_ridge_name) {
    t.push_back({"weights", {L, c.basis * C + 1, P * C}});
  }
  if (c.info.kind == model_kind::forecaster) t.push_back({"residual_covariance", {L, C, C}});
  return t;
}

std::string shape_text(const std::vector<std::int64_t>& s) {
  std::string r = "[";
  for (std::size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + "]";
}

// Checks presence, shapes, extras and value constraints; returns a sentence naming the tensor.
std::optional<std::string> check_tensors(const model_file& m, const common_meta& c, std::string_view source) {
  tensor_list want = tensors_for(c);
  std::string src(source);
  for (const auto& [name, shape] : want) {
    const model_tensor* t = m.find(name);
    if (!t) return src + ": tensor '" + name + "' is missing (architecture " + c.info.architecture + " needs it, shape " + shape_text(shape) + ")";
    if (t->shape != shape)
      return src + ": tensor '" + name + "' has shape " + shape_text(t->shape) + " but architecture " +
             c.info.architecture + " with this metadata needs " + shape_text(shape);
  }
  for (const auto& t : m.tensors) {
    bool known = std::any_of(want.begin(), want.end(), [&](const auto& w) { return w.first == t.name; });
    if (!known) return src + ": tensor '" + t.name + "' is not part of architecture " + c.info.architecture;
  }
  if (const model_tensor* cov = m.find("residual_covariance")) {
    const int C = int(c.info.channels.size());
    for (std::size_t l = 0; l < c.info.labels.size(); ++l) {
      Eigen::Map<const Eigen::MatrixXf> s(cov->values.data() + l * C * C, C, C);
      Eigen::MatrixXd sd = s.cast<double>();
      if ((sd - sd.transpose()).cwiseAbs().maxCoeff() > 1e-6 * std::max(1.0, sd.cwiseAbs().maxCoeff()))
        return src + ": tensor 'residual_covariance' of label '" + c.info.labels[l] + "' is not symmetric";
      Eigen::LLT<Eigen::MatrixXd> llt(sd);
      if (llt.info() != Eigen::Success)
        return src + ": tensor 'residual_covariance' of label '" + c.info.labels[l] + "' is not positive definite";
    }
  }
  if (const model_tensor* p = m.find("prior")) {
    double sum = 0;
    for (std::size_t l = 0; l < p->values.size(); ++l) {
      if (!(p->values[l] > 0)) return src + ": tensor 'prior' of class '" + c.info.labels[l] + "' is not positive";
      sum += p->values[l];
    }
    if (std::abs(sum - 1) > 1e-3) return src + ": tensor 'prior' does not sum to 1 (it sums to " + std::to_string(sum) + ")";
  }
  return std::nullopt;
}

const float* tensor_data(const model_file& m, const std::string& name) { return m.find(name)->values.data(); }

// Row-wise layer norm of rows [r0, r0+n) of x into y.
void layer_norm(const mat& x, mat& y, int r0, int n, const float* w, const float* b) {
  const int d = int(x.cols());
  crow wr(w, d), br(b, d);
  for (int r = r0; r < r0 + n; ++r) {
    float mean = x.row(r).mean();
    float var = (x.row(r).array() - mean).square().mean();
    float inv = 1.0f / std::sqrt(var + layer_norm_eps);
    y.row(r) = ((x.row(r).array() - mean) * inv).matrix().cwiseProduct(wr) + br;
  }
}

// y = W x + b for a few tokens (rows of X), with the weights transposed at load (Wt: in x out,
// row-major) so that each step of the inner loop is a broadcast of one input times a contiguous
// run of 16 outputs: two tokens at a time keep 2 x 16 accumulators in registers, and the weights
// are read once per pair of tokens. For the short windows of on-line classification and the
// single-token forecast steps, where the general matrix product spends most of its time packing
// its operands. mode: 0 writes Y = XW + b, 1 adds (Y += XW + b), 2 writes max(0, XW + b).
template <int mode>
void small_linear(const float* X, int ldx, int n, int in, const float* Wt, int out, const float* b, float* Y,
                  int ldy) {
  constexpr int B = 16;
  using block = Eigen::Array<float, B, 1>;  // fixed size: four SSE packets, kept in registers
  using in_block = Eigen::Map<const block, Eigen::Unaligned>;
  using out_block = Eigen::Map<block, Eigen::Unaligned>;
  auto put = [](float* y, const block& v) {
    out_block dst(y);
    if constexpr (mode == 0) dst = v;
    else if constexpr (mode == 1) dst += v;
    else dst = v.max(0.0f);
  };
  int o = 0;
  for (; o + B <= out; o += B) {
    int t = 0;
    for (; t + 2 <= n; t += 2) {
      const float *x0 = X + std::size_t(t) * ldx, *x1 = x0 + ldx;
      block a0 = in_block(b + o), a1 = a0;
      for (int k = 0; k < in; ++k) {
        const block w = in_block(Wt + std::size_t(k) * out + o);
        a0 += x0[k] * w;
        a1 += x1[k] * w;
      }
      put(Y + std::size_t(t) * ldy + o, a0);
      put(Y + std::size_t(t + 1) * ldy + o, a1);
    }
    for (; t < n; ++t) {
      const float* x0 = X + std::size_t(t) * ldx;
      block a0 = in_block(b + o);
      for (int k = 0; k < in; ++k) a0 += x0[k] * in_block(Wt + std::size_t(k) * out + o);
      put(Y + std::size_t(t) * ldy + o, a0);
    }
  }
  for (; o < out; ++o)  // outputs beyond the last block of 16
    for (int t = 0; t < n; ++t) {
      float a = b[o];
      for (int k = 0; k < in; ++k) a += X[std::size_t(t) * ldx + k] * Wt[std::size_t(k) * out + o];
      float* y = Y + std::size_t(t) * ldy + o;
      if constexpr (mode == 0) *y = a;
      else if constexpr (mode == 1) *y += a;
      else *y = a > 0.0f ? a : 0.0f;
    }
}

std::vector<float> transposed(const float* w, int rows, int cols) {
  std::vector<float> t(std::size_t(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) t[std::size_t(c) * rows + r] = w[std::size_t(r) * cols + c];
  return t;
}

// A pre-norm Transformer stack with its buffers: rows of h are tokens; K and V are cached per
// layer, so running tokens [start, start+n) attends to tokens [0, start+n) (causal: token i to
// tokens <= i) without recomputing earlier ones.
struct transformer_stack {
  struct layer {
    const float *n1w, *n1b, *qkv_w, *qkv_b, *out_w, *out_b, *n2w, *n2b, *f1w, *f1b, *f2w, *f2b;
    std::vector<float> qkv_t, out_t, f1_t, f2_t;  // the weights transposed, for small_linear
  };
  // Up to this many new tokens run through small_linear and the fused attention; more through
  // Eigen's matrix products, which win once the operands are large enough to amortise packing.
  static constexpr int small_tokens = 128;
  int d = 0, heads = 0, ffn = 0, tokens = 0, features = 0;
  const float *in_w = nullptr, *in_b = nullptr, *pos = nullptr, *fn_w = nullptr, *fn_b = nullptr;
  std::vector<float> in_t;
  std::vector<layer> layers;
  mat feat, h, a, qkv, attn, f, scores, out;
  std::vector<mat> kt_cache, v_cache;  // per layer: keys transposed (d x tokens), values
  std::vector<float> head_scores;  // fused attention: heads x tokens
  std::vector<float> qs_dynamic;   // fused attention: one head's scaled query (other head sizes)

  void init(const model_file& m, const common_meta& c, int max_tokens) {
    d = c.d_model;
    heads = c.heads;
    ffn = c.ffn;
    tokens = max_tokens;
    features = 2 * int(c.info.channels.size());
    in_w = tensor_data(m, "input.weight");
    in_b = tensor_data(m, "input.bias");
    pos = tensor_data(m, "position");
    fn_w = tensor_data(m, "final_norm.weight");
    fn_b = tensor_data(m, "final_norm.bias");
    in_t = transposed(in_w, d, features);
    for (int i = 0; i < c.layers; ++i) {
      std::string p = "layers." + std::to_string(i) + ".";
      auto g = [&](const char* s) { return tensor_data(m, p + s); };
      layer L{g("norm1.weight"), g("norm1.bias"), g("attention.qkv.weight"), g("attention.qkv.bias"),
              g("attention.out.weight"), g("attention.out.bias"), g("norm2.weight"), g("norm2.bias"),
              g("ffn.in.weight"), g("ffn.in.bias"), g("ffn.out.weight"), g("ffn.out.bias"), {}, {}, {}, {}};
      L.qkv_t = transposed(L.qkv_w, 3 * d, d);
      L.out_t = transposed(L.out_w, d, d);
      L.f1_t = transposed(L.f1w, ffn, d);
      L.f2_t = transposed(L.f2w, d, ffn);
      layers.push_back(std::move(L));
    }
    feat = mat::Zero(tokens, features);
    h = a = attn = out = mat::Zero(tokens, d);
    qkv = mat::Zero(tokens, 3 * d);
    f = mat::Zero(tokens, ffn);
    scores = mat::Zero(tokens, tokens);
    kt_cache.assign(layers.size(), mat::Zero(d, tokens));
    v_cache.assign(layers.size(), mat::Zero(tokens, d));
    head_scores.assign(std::size_t(heads) * tokens, 0.0f);
    qs_dynamic.assign(std::size_t(d / heads), 0.0f);
  }

  // h rows [start, start+n) = feat rows W_in^T + b_in + position[start + i] (+ extra row).
  void embed(int start, int n, const float* extra) {
    if (n <= small_tokens) {
      small_linear<0>(feat.row(start).data(), features, n, features, in_t.data(), d, in_b, h.row(start).data(), d);
    } else {
      cmap win(in_w, d, features);
      h.middleRows(start, n).noalias() = feat.middleRows(start, n) * win.transpose();
      h.middleRows(start, n).rowwise() += crow(in_b, d);
    }
    h.middleRows(start, n) += cmap(pos + std::size_t(start) * d, n, d);
    if (extra) h.middleRows(start, n).rowwise() += crow(extra, d);
  }

  // Attention of tokens [start, start+n) over the cached keys and values, head by head, without
  // matrix products, and over the visible keys only (causal: token i sees keys <= i, so the
  // masked half of the score matrix is never computed). The keys are cached transposed (one row
  // of tokens per channel), so that a query's scores are hd contiguous multiply-adds over the
  // visible keys, s += (q_c / sqrt(hd)) K^T_c; then the softmax over that contiguous row, then
  // the output as the sum of p(u) v_u. HD is the head size when it is one of the common ones
  // (fixed-size Eigen vectors: unrolled packets), else Eigen::Dynamic.
  template <int HD>
  void fused_attention(std::size_t li, int start, int n, bool causal, float scale) {
    using vec = Eigen::Matrix<float, HD, 1>;
    using cvec_map = Eigen::Map<const vec, Eigen::Unaligned>;
    using vec_map = Eigen::Map<vec, Eigen::Unaligned>;
    using arr_map = Eigen::Map<Eigen::ArrayXf>;
    constexpr int B = 8;
    using block = Eigen::Array<float, B, 1>;
    using cblock_map = Eigen::Map<const block, Eigen::Unaligned>;
    using block_map = Eigen::Map<block, Eigen::Unaligned>;
    const int hd = d / heads, seen = start + n;
    const mat& Kt = kt_cache[li];
    const mat& V = v_cache[li];
    for (int i = 0; i < n; ++i) {
      const int row = start + i, visible = causal ? row + 1 : seen;
      const float* q = qkv.row(row).data();
      float* o = attn.row(row).data();
      for (int hh = 0; hh < heads; ++hh) {
        const int c0 = hh * hd;
        float* sc = head_scores.data() + std::size_t(hh) * tokens;
        const float* kt = Kt.row(c0).data();
        std::array<float, HD == Eigen::Dynamic ? 1 : HD> qs_fixed{};
        float* qs = HD == Eigen::Dynamic ? qs_dynamic.data() : qs_fixed.data();
        for (int c = 0; c < hd; ++c) qs[c] = q[c0 + c] * scale;
        // Eight keys at a time: the hd multiply-adds accumulate in registers, and so does the
        // running maximum of the scores.
        int u = 0;
        block top = block::Constant(-std::numeric_limits<float>::infinity());
        for (; u + B <= visible; u += B) {
          block acc = qs[0] * cblock_map(kt + u);
          for (int c = 1; c < (HD == Eigen::Dynamic ? hd : HD); ++c) acc += qs[c] * cblock_map(kt + std::size_t(c) * tokens + u);
          block_map(sc + u) = acc;
          top = top.max(acc);
        }
        float mx = top.maxCoeff();
        for (; u < visible; ++u) {
          float acc = 0;
          for (int c = 0; c < hd; ++c) acc += qs[c] * kt[std::size_t(c) * tokens + u];
          sc[u] = acc;
          mx = std::max(mx, acc);
        }
        // The weights stay unnormalised; the weighted sum of the values is divided once.
        arr_map s(sc, visible);
        s = (s - mx).exp();
        const float total = s.sum();
        vec_map acc(o + c0, hd);
        acc.setZero();
        for (int v = 0; v < visible; ++v) acc += s[v] * cvec_map(V.row(v).data() + c0, hd);
        acc *= 1.0f / total;
      }
    }
  }

  void fused_attention(std::size_t li, int start, int n, bool causal, float scale) {
    switch (d / heads) {
      case 4: fused_attention<4>(li, start, n, causal, scale); break;
      case 8: fused_attention<8>(li, start, n, causal, scale); break;
      case 16: fused_attention<16>(li, start, n, causal, scale); break;
      default: fused_attention<Eigen::Dynamic>(li, start, n, causal, scale);
    }
  }

  // Runs tokens [start, start+n) through the stack. Only the outputs of rows >= first_output are
  // wanted (the forecaster needs the last history token's, the classifier every row's): in the
  // last layer the other rows need only their keys and values (for the cache), so their
  // attention, projections and FFN are skipped.
  void run(int start, int n, bool causal, int first_output = 0) {
    const int hd = d / heads;
    const float scale = 1.0f / std::sqrt(float(hd));
    const int seen = start + n;
    for (std::size_t li = 0; li < layers.size(); ++li) {
      const layer& L = layers[li];
      layer_norm(h, a, start, n, L.n1w, L.n1b);
      auto q = qkv.middleRows(start, n);
      if (n <= small_tokens) {
        small_linear<0>(a.row(start).data(), d, n, d, L.qkv_t.data(), 3 * d, L.qkv_b, q.data(), 3 * d);
      } else {
        q.noalias() = a.middleRows(start, n) * cmap(L.qkv_w, 3 * d, d).transpose();
        q.rowwise() += crow(L.qkv_b, 3 * d);
      }
      kt_cache[li].middleCols(start, n) = q.middleCols(d, d).transpose();
      v_cache[li].middleRows(start, n) = q.middleCols(2 * d, d);
      // Rows [r0, r0 + m) go on through this layer.
      const int r0 = li + 1 == layers.size() ? std::clamp(first_output, start, seen - 1) : start, m = seen - r0;
      const bool small = m <= small_tokens;
      if (small || causal) {
        fused_attention(li, r0, m, causal, scale);
      } else {  // a long window without mask: the score matrix is dense, matrix products win
        const mat& Kt = kt_cache[li];
        for (int hh = 0; hh < heads; ++hh) {
          auto sc = scores.topLeftCorner(m, seen);
          sc.noalias() = qkv.block(r0, hh * hd, m, hd) * Kt.block(hh * hd, 0, hd, seen);
          sc *= scale;
          for (int i = 0; i < m; ++i) {
            float mx = sc.row(i).maxCoeff();
            sc.row(i) = (sc.row(i).array() - mx).exp().matrix();
            sc.row(i) /= sc.row(i).sum();
          }
          attn.block(r0, hh * hd, m, hd).noalias() = sc * v_cache[li].block(0, hh * hd, seen, hd);
        }
      }
      if (small) {
        small_linear<1>(attn.row(r0).data(), d, m, d, L.out_t.data(), d, L.out_b, h.row(r0).data(), d);
        layer_norm(h, a, r0, m, L.n2w, L.n2b);
        small_linear<2>(a.row(r0).data(), d, m, d, L.f1_t.data(), ffn, L.f1b, f.row(r0).data(), ffn);
        small_linear<1>(f.row(r0).data(), ffn, m, ffn, L.f2_t.data(), d, L.f2b, h.row(r0).data(), d);
        continue;
      }
      h.middleRows(r0, m).noalias() += attn.middleRows(r0, m) * cmap(L.out_w, d, d).transpose();
      h.middleRows(r0, m).rowwise() += crow(L.out_b, d);
      layer_norm(h, a, r0, m, L.n2w, L.n2b);
      auto fr = f.middleRows(r0, m);
      fr.noalias() = a.middleRows(r0, m) * cmap(L.f1w, ffn, d).transpose();
      fr.rowwise() += crow(L.f1b, ffn);
      fr = fr.cwiseMax(0.0f);
      h.middleRows(r0, m).noalias() += fr * cmap(L.f2w, d, ffn).transpose();
      h.middleRows(r0, m).rowwise() += crow(L.f2b, d);
    }
    const int r0 = std::clamp(first_output, start, seen - 1);
    layer_norm(h, out, r0, seen - r0, fn_w, fn_b);
  }
};

}  // namespace

std::optional<forecast_target> forecaster_target(const model_file& m) {
  auto t = metadata_string(m, "target");
  if (!t) return forecast_target::difference;
  return parse_forecast_target(*t);
}

std::optional<delta_scaling> forecaster_delta_scaling(const model_file& m) {
  auto s = metadata_string(m, "delta_scaling");
  if (!s) return delta_scaling::global;
  return parse_delta_scaling(*s);
}

namespace {

std::optional<std::string> check_history(const predictor_info& info, std::span<const float> history, int label,
                                         std::span<float> out) {
  const std::size_t C = info.channels.size();
  if (history.size() != std::size_t(info.window) * C)
    return "the history holds " + std::to_string(history.size() / std::max<std::size_t>(C, 1)) +
           " samples but the forecaster needs a window of W = " + std::to_string(info.window);
  if (label < 0 || std::size_t(label) >= info.labels.size())
    return "label index " + std::to_string(label) + " is not one of the model's " + std::to_string(info.labels.size()) + " labels";
  if (out.size() % C != 0 || out.empty() || out.size() / C > std::size_t(info.horizon))
    return "the output must hold 1 to P = " + std::to_string(info.horizon) + " samples of " + std::to_string(C) + " channels";
  return std::nullopt;
}

class transformer_forecaster final : public forecaster {
 public:
  transformer_forecaster(model_file m, const common_meta& c) : file_(std::move(m)), meta_(c) {
    info_ = c.info;
    const int W = info_.window, P = info_.horizon;
    stack_.init(file_, c, W + P - 1);
    label_emb_ = tensor_data(file_, "label_embedding");
    out_w_ = tensor_data(file_, "output.weight");
    out_b_ = tensor_data(file_, "output.bias");
    const int C = int(info_.channels.size());
    for (int j = 0; j < C; ++j) {
      mean_[j] = float(c.mean[j]);
      inv_std_[j] = float(1.0 / c.std_dev[j]);
      delta_std_[j] = float(c.delta_std[j]);
    }
    // One row of difference scales per label: delta_std for each, or the label's own scales.
    for (std::size_t l = 0; l < info_.labels.size(); ++l)
      for (int j = 0; j < C; ++j)
        label_delta_.push_back(c.label_delta_std.empty() ? delta_std_[j] : float(c.label_delta_std[l * std::size_t(C) + j]));
    y_ = Eigen::RowVectorXf::Zero(C);
    x_ = Eigen::RowVectorXf::Zero(C);
  }
  std::optional<std::string> forecast(std::span<const float> history, int label, std::span<float> out) override {
    if (auto e = check_history(info_, history, label, out)) return e;
    const int W = info_.window, C = int(info_.channels.size()), k = int(out.size()) / C;
    const float* delta = label_delta_.data() + std::size_t(label) * std::size_t(C);
    for (int t = 0; t < W; ++t)
      for (int j = 0; j < C; ++j) {
        const float x = history[std::size_t(t) * C + j];
        stack_.feat(t, j) = (x - mean_[j]) * inv_std_[j];
        stack_.feat(t, C + j) = t == 0 ? 0.0f : (x - history[std::size_t(t - 1) * C + j]) / delta[j];
      }
    const float* emb = label_emb_ + std::size_t(label) * stack_.d;
    stack_.embed(0, W, emb);
    stack_.run(0, W, true, W - 1);
    for (int j = 0; j < C; ++j) x_[j] = history[std::size_t(W - 1) * C + j];
    for (int step = 0; step < k; ++step) {
      const int t = W - 1 + step;  // the token whose output predicts sample t + 1
      if (step > 0) {
        for (int j = 0; j < C; ++j) {
          stack_.feat(t, j) = (x_[j] - mean_[j]) * inv_std_[j];
          stack_.feat(t, C + j) = y_[j];
        }
        stack_.embed(t, 1, emb);
        stack_.run(t, 1, true);
      }
      y_.noalias() = stack_.out.row(t) * cmap(out_w_, C, stack_.d).transpose();
      y_ += crow(out_b_, C);
      // target second_difference: the head gives the change of the normalised difference.
      if (meta_.second_difference)
        for (int j = 0; j < C; ++j) y_[j] += stack_.feat(t, C + j);
      for (int j = 0; j < C; ++j) {
        x_[j] += y_[j] * delta[j];
        out[std::size_t(step) * C + j] = x_[j];
      }
    }
    return std::nullopt;
  }
  void set_covariance() { residual_covariance_ = file_.find("residual_covariance")->values; }

 private:
  model_file file_;
  common_meta meta_;
  transformer_stack stack_;
  const float *label_emb_ = nullptr, *out_w_ = nullptr, *out_b_ = nullptr;
  std::array<float, 64> mean_{}, inv_std_{}, delta_std_{};
  std::vector<float> label_delta_;  // L x C: the difference scale of each label and channel
  Eigen::RowVectorXf y_, x_;
};

class transformer_classifier final : public classifier {
 public:
  transformer_classifier(model_file m, const common_meta& c) : file_(std::move(m)) {
    info_ = c.info;
    stack_.init(file_, c, info_.max_length);
    head_w_ = tensor_data(file_, "head.weight");
    head_b_ = tensor_data(file_, "head.bias");
    prior_ = file_.find("prior")->values;
    const int C = int(info_.channels.size());
    for (int j = 0; j < C; ++j) {
      mean_[j] = float(c.mean[j]);
      inv_std_[j] = float(1.0 / c.std_dev[j]);
      inv_delta_std_[j] = float(1.0 / c.delta_std[j]);
    }
    pooled_ = Eigen::RowVectorXf::Zero(stack_.d);
    logits_ = Eigen::RowVectorXf::Zero(Eigen::Index(info_.labels.size()));
  }
  std::optional<std::string> classify(std::span<const float> window, std::span<float> probabilities) override {
    const std::size_t C = info_.channels.size(), L = info_.labels.size();
    if (window.empty() || window.size() % C != 0 || window.size() / C > std::size_t(info_.max_length))
      return "the window must hold 1 to " + std::to_string(info_.max_length) + " samples of " + std::to_string(C) + " channels";
    if (probabilities.size() != L) return "the output must hold one probability per class (" + std::to_string(L) + ")";
    const int n = int(window.size() / C);
    for (int t = 0; t < n; ++t)
      for (std::size_t j = 0; j < C; ++j) {
        const float x = window[t * C + j];
        stack_.feat(t, j) = (x - mean_[j]) * inv_std_[j];
        stack_.feat(t, C + j) = t == 0 ? 0.0f : (x - window[(t - 1) * C + j]) * inv_delta_std_[j];
      }
    stack_.embed(0, n, nullptr);
    stack_.run(0, n, false);
    pooled_ = stack_.out.topRows(n).colwise().mean();
    logits_.noalias() = pooled_ * cmap(head_w_, Eigen::Index(L), stack_.d).transpose();
    logits_ += crow(head_b_, Eigen::Index(L));
    const float mx = logits_.maxCoeff();
    logits_ = (logits_.array() - mx).exp().matrix();
    const float sum = logits_.sum();
    for (std::size_t l = 0; l < L; ++l) probabilities[l] = logits_[Eigen::Index(l)] / sum;
    return std::nullopt;
  }

 private:
  model_file file_;
  transformer_stack stack_;
  const float *head_w_ = nullptr, *head_b_ = nullptr;
  std::array<float, 64> mean_{}, inv_std_{}, inv_delta_std_{};
  Eigen::RowVectorXf pooled_, logits_;
};

class constant_velocity final : public forecaster {
 public:
  explicit constant_velocity(const model_file& m, const common_meta& c) {
    info_ = c.info;
    residual_covariance_ = m.find("residual_covariance")->values;
  }
  std::optional<std::string> forecast(std::span<const float> history, int label, std::span<float> out) override {
    if (auto e = check_history(info_, history, label, out)) return e;
    const std::size_t C = info_.channels.size(), W = std::size_t(info_.window), k = out.size() / C;
    // x̂_{W-1+s} = x_{W-1} + s (x_{W-1} - x_{W-2})
    for (std::size_t s = 1; s <= k; ++s)
      for (std::size_t j = 0; j < C; ++j) {
        const float last = history[(W - 1) * C + j], v = last - history[(W - 2) * C + j];
        out[(s - 1) * C + j] = last + float(s) * v;
      }
    return std::nullopt;
  }
};

class dct_ridge final : public forecaster {
 public:
  dct_ridge(model_file m, const common_meta& c) : file_(std::move(m)), basis_(c.basis) {
    info_ = c.info;
    residual_covariance_ = file_.find("residual_covariance")->values;
    weights_ = tensor_data(file_, "weights");
    auto b = dct_basis(basis_, info_.window);
    basis_matrix_ = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                        b.data(), basis_, info_.window)
                        .cast<float>();
    const int C = int(info_.channels.size());
    rel_ = mat::Zero(info_.window, C);
    coef_ = mat::Zero(basis_, C);
    phi_ = Eigen::RowVectorXf::Zero(basis_ * C + 1);
    y_ = Eigen::RowVectorXf::Zero(info_.horizon * C);
  }
  std::optional<std::string> forecast(std::span<const float> history, int label, std::span<float> out) override {
    if (auto e = check_history(info_, history, label, out)) return e;
    const int C = int(info_.channels.size()), W = info_.window, P = info_.horizon, F = basis_ * C + 1;
    for (int t = 0; t < W; ++t)
      for (int j = 0; j < C; ++j) rel_(t, j) = history[std::size_t(t) * C + j] - history[std::size_t(W - 1) * C + j];
    coef_.noalias() = basis_matrix_ * rel_;
    for (int j = 0; j < C; ++j)
      for (int k = 0; k < basis_; ++k) phi_[j * basis_ + k] = coef_(k, j);
    phi_[F - 1] = 1.0f;
    y_.noalias() = phi_ * cmap(weights_ + std::size_t(label) * F * P * C, F, P * C);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = history[std::size_t(W - 1) * C + i % C] + y_[Eigen::Index(i)];
    return std::nullopt;
  }

 private:
  model_file file_;
  int basis_;
  const float* weights_ = nullptr;
  mat basis_matrix_, rel_, coef_;
  Eigen::RowVectorXf phi_, y_;
};

}  // namespace

int predictor_info::label_index(std::string_view label) const {
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == label) return int(i);
  return -1;
}

std::span<const float> forecaster::residual_covariance(int label) const {
  const std::size_t C = info_.channels.size();
  return std::span<const float>(residual_covariance_).subspan(std::size_t(label) * C * C, C * C);
}

std::span<const architecture_info> architectures() { return registry; }

const architecture_info* find_architecture(std::string_view name) {
  for (const auto& a : registry)
    if (a.name == name) return &a;
  return nullptr;
}

result<tensor_list> expected_tensors(const model_file& m, std::string_view source) {
  common_meta c;
  if (auto e = parse_meta(m, source, c)) return result<tensor_list>::fail(*e);
  result<tensor_list> r;
  r.value = tensors_for(c);
  return r;
}

result<std::unique_ptr<forecaster>> make_forecaster(model_file m, std::string_view source) {
  using R = std::unique_ptr<forecaster>;
  common_meta c;
  if (auto e = parse_meta(m, source, c)) return result<R>::fail(*e);
  if (c.info.kind != model_kind::forecaster)
    return result<R>::fail(std::string(source) + ": architecture " + c.info.architecture +
                           " is a classifier, not a forecaster");
  if (auto e = check_tensors(m, c, source)) return result<R>::fail(*e);
  result<R> r;
  if (c.info.architecture == transformer_forecaster_name) {
    auto p = std::make_unique<transformer_forecaster>(std::move(m), c);
    p->set_covariance();
    r.value = std::move(p);
  } else if (c.info.architecture == constant_velocity_name) {
    r.value = std::make_unique<constant_velocity>(m, c);
  } else {
    r.value = std::make_unique<dct_ridge>(std::move(m), c);
  }
  return r;
}

result<std::unique_ptr<classifier>> make_classifier(model_file m, std::string_view source) {
  using R = std::unique_ptr<classifier>;
  common_meta c;
  if (auto e = parse_meta(m, source, c)) return result<R>::fail(*e);
  if (c.info.kind != model_kind::classifier)
    return result<R>::fail(std::string(source) + ": architecture " + c.info.architecture +
                           " is a forecaster, not a classifier");
  if (auto e = check_tensors(m, c, source)) return result<R>::fail(*e);
  result<R> r;
  r.value = std::make_unique<transformer_classifier>(std::move(m), c);
  return r;
}

result<std::unique_ptr<forecaster>> load_forecaster(const std::filesystem::path& path) {
  auto f = read_model_file(path);
  if (!f) return result<std::unique_ptr<forecaster>>::fail(f);
  return make_forecaster(std::move(*f.value), path.string());
}

result<std::unique_ptr<classifier>> load_classifier(const std::filesystem::path& path) {
  auto f = read_model_file(path);
  if (!f) return result<std::unique_ptr<classifier>>::fail(f);
  return make_classifier(std::move(*f.value), path.string());
}

std::vector<double> dct_basis(int basis, int window) {
  std::vector<double> b(std::size_t(basis) * window);
  for (int k = 0; k < basis; ++k) {
    const double s = std::sqrt((k == 0 ? 1.0 : 2.0) / window);
    for (int t = 0; t < window; ++t)
      b[std::size_t(k) * window + t] = s * std::cos(std::numbers::pi * (t + 0.5) * k / window);
  }
  return b;
}

dct_ridge_fit::dct_ridge_fit(int labels, int channels, int window, int horizon, int basis)
    : labels_(labels), channels_(channels), window_(window), horizon_(horizon), basis_(basis),
      basis_matrix_(dct_basis(basis, window)) {
  const std::size_t F = std::size_t(basis) * channels + 1, Y = std::size_t(horizon) * channels;
  gram_.assign(std::size_t(labels) * F * F, 0.0);
  cross_.assign(std::size_t(labels) * F * Y, 0.0);
  counts_.assign(std::size_t(labels), 0);
}

void dct_ridge_fit::add(int label, std::span<const double> history, std::span<const double> future) {
  const int C = channels_, W = window_, K = basis_;
  const std::size_t F = std::size_t(K) * C + 1, Y = std::size_t(horizon_) * C;
  std::vector<double> phi(F, 0.0), y(Y);
  for (int j = 0; j < C; ++j)
    for (int k = 0; k < K; ++k) {
      double s = 0;
      for (int t = 0; t < W; ++t)
        s += basis_matrix_[std::size_t(k) * W + t] * (history[std::size_t(t) * C + j] - history[std::size_t(W - 1) * C + j]);
      phi[std::size_t(j) * K + k] = s;
    }
  phi[F - 1] = 1.0;
  for (std::size_t i = 0; i < Y; ++i) y[i] = future[i] - history[std::size_t(W - 1) * C + i % C];
  double* g = gram_.data() + std::size_t(label) * F * F;
  double* c = cross_.data() + std::size_t(label) * F * Y;
  for (std::size_t a = 0; a < F; ++a) {
    for (std::size_t b = 0; b < F; ++b) g[a * F + b] += phi[a] * phi[b];
    for (std::size_t b = 0; b < Y; ++b) c[a * Y + b] += phi[a] * y[b];
  }
  ++counts_[std::size_t(label)];
}

std::vector<float> dct_ridge_fit::solve(double lambda) const {
  using dmat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Index F = Eigen::Index(basis_) * channels_ + 1, Y = Eigen::Index(horizon_) * channels_;
  std::vector<float> out(std::size_t(labels_) * F * Y, 0.0f);
  for (int l = 0; l < labels_; ++l) {
    if (counts_[std::size_t(l)] == 0) continue;
    dmat g = Eigen::Map<const dmat>(gram_.data() + std::size_t(l) * F * F, F, F);
    for (Eigen::Index i = 0; i + 1 < F; ++i) g(i, i) += lambda;  // the bias is not penalised
    dmat c = Eigen::Map<const dmat>(cross_.data() + std::size_t(l) * F * Y, F, Y);
    dmat w = g.ldlt().solve(c);
    Eigen::Map<Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out.data() + std::size_t(l) * F * Y, F, Y) =
        w.cast<float>();
  }
  return out;
}

}  // namespace maherp::runtime
