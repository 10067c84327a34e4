// The recursive filter: construction, mode choice and the accessors (skeleton; the recursions follow).
#include "maherp/runtime/filter.hpp"

#include <limits>

namespace maherp::runtime {

namespace filter_detail {
struct engine {
  const tables* t = nullptr;
  filter_options o;
  filter_mode mode = filter_mode::exact;
  std::vector<std::string> notes;
  std::int64_t seen = 0;
  std::vector<double> empty;
  std::vector<std::int64_t> contradictions;
};
}  // namespace filter_detail

std::string_view filter_mode_name(filter_mode m) {
  switch (m) {
    case filter_mode::automatic: return "automatic";
    case filter_mode::exact: return "exact";
    case filter_mode::factorised: return "factorised";
  }
  return "?";
}

filter::filter(const tables& t, const filter_options& o)
    : engine_(std::make_unique<filter_detail::engine>()) {
  engine_->t = &t;
  engine_->o = o;
}
filter::~filter() = default;
filter::filter(filter&&) noexcept = default;
filter& filter::operator=(filter&&) noexcept = default;

filter_mode filter::mode() const { return engine_->mode; }
std::vector<std::string> filter::notes() const { return engine_->notes; }
const tables& filter::model() const { return *engine_->t; }
const filter_options& filter::options() const { return engine_->o; }
void filter::reset() { engine_->seen = 0; }
bool filter::step(std::span<const double>) {
  ++engine_->seen;
  return true;
}
bool filter::step(evidence_source&) { return false; }
std::int64_t filter::samples_seen() const { return engine_->seen; }
std::span<const double> filter::label_posterior(int) const { return engine_->empty; }
std::span<const double> filter::run_length_posterior(int) const { return engine_->empty; }
double filter::end_now_probability(int) const { return 0; }
double filter::stream_ended_probability(int) const { return 0; }
std::span<const double> filter::composite_active(int) const { return engine_->empty; }
std::span<const double> filter::composite_active_error(int) const { return engine_->empty; }
std::int64_t filter::composite_start(int) const { return -1; }
double filter::log_evidence() const { return 0; }
std::span<const std::int64_t> filter::contradictions() const { return engine_->contradictions; }
std::size_t filter::product_state_count() const { return 0; }
std::int64_t filter::recorded() const { return 0; }
std::span<const double> filter::recorded_evidence(std::int64_t) const { return engine_->empty; }

std::vector<recognised_interval> map_segmentation(const filter&) { return {}; }
std::vector<int> fixed_lag_labels(const filter&) { return {}; }
smoothed_marginals smooth(const filter&) { return {}; }
prediction predict(const filter&, std::int64_t) { return {}; }

}  // namespace maherp::runtime
