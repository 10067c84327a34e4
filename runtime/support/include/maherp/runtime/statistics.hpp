// The descriptive statistics every score and report uses: mean, standard deviation, root mean
// square error, Pearson's correlation and the Wilson score interval.
//
// One meaning of "undefined" throughout: a function whose value does not exist for its input
// returns an empty std::optional, never NaN and never a stand-in such as 0. A caller that reports
// a stand-in (a report's 0 for "no values") writes it itself with value_or, where the reader of
// the code sees it. Which inputs are undefined is said at each function.
#pragma once

#include <cstddef>
#include <optional>
#include <span>

namespace maherp::runtime {

// The arithmetic mean (sum, then one division by n); empty for no values.
std::optional<double> mean(std::span<const double> v);

// The population standard deviation sqrt(sum (x - mean)² / n), the divisor n and not n - 1: the
// spread of the values at hand, as the evaluation reports it. Empty for no values; 0 for one.
struct mean_sd {
  double mean = 0, sd = 0;
  std::size_t count = 0;
};
std::optional<mean_sd> mean_and_population_sd(std::span<const double> v);

// Root mean square error of `predicted` against `truth` over their first n = min(sizes) values:
// sqrt(sum (predicted - truth)² / n). Empty when n = 0.
std::optional<double> rmse(std::span<const double> predicted, std::span<const double> truth);

// The RMSE pooled over every sample added (not a mean of per-window RMSEs): the squared errors are
// summed across all the windows and divided once by their total count.
class pooled_rmse {
 public:
  void add(double predicted, double truth) {
    squared_error_ += (predicted - truth) * (predicted - truth);
    ++count_;
  }
  std::size_t count() const { return count_; }
  // Empty when no sample was added.
  std::optional<double> value() const;

 private:
  double squared_error_ = 0;
  std::size_t count_ = 0;
};

// Pearson's correlation coefficient of x and y over their first n = min(sizes) values,
// sxy / sqrt(sxx syy) clamped to [-1, 1] against rounding. Empty when n < 2, when either side is
// constant (sxx or syy is 0), or when the population standard deviation of either side is below
// `min_sd` (a signal that barely moves, whose correlation is noise).
std::optional<double> pearson_correlation(std::span<const double> x, std::span<const double> y,
                                          double min_sd = 0);

// Wilson score interval of a binomial proportion, `successes` of `n`, at the normal quantile z
// (1.96: 95 %): (p + z²/2n ± z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n), kept within [0, 1].
// Empty when n = 0 (no trials: every proportion is as likely).
struct proportion_interval {
  double low = 0, high = 1;
};
std::optional<proportion_interval> wilson_interval(std::size_t successes, std::size_t n,
                                                   double z = 1.96);

}  // namespace maherp::runtime
