#include "recal/registration/engine/line_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "recal/core/error.hpp"

namespace recal {

void LineSearchOptions::validate() const {
  auto check = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("line search: ") + what, ErrorKind::kUsage);
  };
  check(sufficient_decrease > 0 && sufficient_decrease < 1, "sufficient_decrease (mu) must be in (0, 1)");
  check(curvature >= sufficient_decrease && curvature < 1, "curvature (eta) must be in [mu, 1)");
  check(step_min >= 0 && step_max > step_min && std::isfinite(step_max), "need 0 <= step_min < step_max");
  check(relative_interval_tolerance >= 0, "relative_interval_tolerance must not be negative");
  check(max_evaluations >= 1, "max_evaluations must be at least 1");
}

namespace {

struct Sample {
  double step = 0;
  double value = 0;
  double slope = 0;
};

// The cubic that interpolates value and slope at a and b: its coefficient of alpha^3 and its local minimiser.
struct Cubic {
  double leading = 0;
  std::optional<double> minimiser;
};

Cubic cubic_through(const Sample& a, const Sample& b) {
  Cubic cubic;
  const double h = b.step - a.step;
  if (h == 0) return cubic;
  // p(a + s) = f_a + g_a s + c2 s^2 + c3 s^3 with p(b) = f_b, p'(b) = g_b.
  const double rise = b.value - a.value - a.slope * h;  // c2 h^2 + c3 h^3
  const double turn = b.slope - a.slope;                // 2 c2 h + 3 c3 h^2
  const double c2 = (3 * rise - turn * h) / (h * h);
  const double c3 = (turn * h - 2 * rise) / (h * h * h);
  cubic.leading = c3;
  const double discriminant = c2 * c2 - 3 * c3 * a.slope;
  if (!(discriminant >= 0) || !std::isfinite(discriminant)) return cubic;
  // The root of p' where p'' = 2 sqrt(discriminant) >= 0, written without the cancellation of -c2 + sqrt(.).
  const double root = std::sqrt(discriminant);
  if (c2 + root != 0) {
    cubic.minimiser = a.step - a.slope / (c2 + root);
  } else if (c3 != 0) {
    cubic.minimiser = a.step + (root - c2) / (3 * c3);
  }
  return cubic;
}

// Minimiser of the quadratic that interpolates the value and slope at a and the value at b.
std::optional<double> quadratic_minimiser(const Sample& a, const Sample& b) {
  const double h = b.step - a.step;
  if (h == 0) return std::nullopt;
  const double curvature = (b.value - a.value - a.slope * h) / (h * h);
  if (!(curvature > 0)) return std::nullopt;
  return a.step - a.slope / (2 * curvature);
}

// Minimiser of the quadratic that interpolates the slopes at a and b (the secant step).
std::optional<double> secant_minimiser(const Sample& a, const Sample& b) {
  if (a.slope == b.slope) return std::nullopt;
  return a.step + (b.step - a.step) * a.slope / (a.slope - b.slope);
}

struct Interval {
  Sample lower;  // alpha_l: the end with the lowest function value
  Sample upper;  // alpha_u (equal to lower until the first update)
  bool bracketed = false;
};

constexpr double kExtrapolateMin = 1.1;  // delta_min, sec. 4
constexpr double kExtrapolateMax = 4.0;  // delta_max
constexpr double kShrink = 0.66;         // the interval must shrink by this factor in two trials (sec. 4)

// The next trial step from the interval ends l, u and the trial t (values of the function the search is on), the
// four cases of sec. 4. Sets `bracketed` once a minimiser is known to lie between two steps.
double next_trial(const Sample& l, const Sample& u, const Sample& t, bool& bracketed, const LineSearchOptions& o) {
  const double midpoint = 0.5 * (l.step + t.step);
  const double direction = t.step > l.step ? 1.0 : -1.0;
  const double bound = direction > 0 ? o.step_max : o.step_min;
  if (t.value > l.value) {
    // Case 1: a higher value; the minimiser lies between l and t.
    bracketed = true;
    const Cubic cubic = cubic_through(l, t);
    const std::optional<double> quadratic = quadratic_minimiser(l, t);
    if (!cubic.minimiser) return quadratic.value_or(midpoint);
    const double c = *cubic.minimiser;
    if (!quadratic) return c;
    return std::abs(c - l.step) < std::abs(*quadratic - l.step) ? c : c + 0.5 * (*quadratic - c);
  }
  if (t.slope * l.slope < 0) {
    // Case 2: lower value, the slope changed sign: the minimiser lies between l and t.
    bracketed = true;
    const Cubic cubic = cubic_through(l, t);
    const std::optional<double> secant = secant_minimiser(l, t);
    if (!cubic.minimiser) return secant.value_or(midpoint);
    const double c = *cubic.minimiser;
    if (!secant) return c;
    return std::abs(c - t.step) >= std::abs(*secant - t.step) ? c : *secant;
  }
  if (std::abs(t.slope) <= std::abs(l.slope)) {
    // Case 3: lower value, same slope sign, the slope's magnitude decreased.
    const Cubic cubic = cubic_through(l, t);
    const bool cubic_beyond = cubic.minimiser && cubic.leading * direction >= 0 &&
                              (*cubic.minimiser - t.step) * direction > 0;
    const double c = cubic_beyond ? *cubic.minimiser : bound;
    const double s = secant_minimiser(l, t).value_or(bound);
    if (bracketed) {
      const double step = std::abs(c - t.step) < std::abs(s - t.step) ? c : s;
      const double limit = t.step + kShrink * (u.step - t.step);
      return direction > 0 ? std::min(limit, step) : std::max(limit, step);
    }
    return std::abs(c - t.step) > std::abs(s - t.step) ? c : s;
  }
  // Case 4: lower value, same slope sign, the slope did not flatten.
  if (bracketed) return cubic_through(t, u).minimiser.value_or(0.5 * (t.step + u.step));
  return bound;
}

// The updating algorithm of sec. 2 on the function the search is on (l, u, t), applied to the stored phi samples.
void update_interval(const Sample& l, const Sample& t, const Sample& phi_t, Interval& interval) {
  if (t.value > l.value) {
    interval.upper = phi_t;
    return;
  }
  if (t.slope * (l.step - t.step) < 0) interval.upper = interval.lower;
  interval.lower = phi_t;
}

}  // namespace

LineSearchResult more_thuente_line_search(const LineSearchFunction& phi, double value0, double slope0,
                                          double initial_step, const LineSearchOptions& options) {
  options.validate();
  LineSearchResult result;
  result.value = value0;
  result.slope = slope0;
  if (!(slope0 < 0) || !std::isfinite(value0)) return result;  // kNotDescent

  const double mu = options.sufficient_decrease;
  const double eta = options.curvature;
  // psi(alpha) = phi(alpha) - phi(0) - mu alpha phi'(0), the first stage's function (sec. 3).
  auto psi = [&](const Sample& p) {
    return Sample{p.step, p.value - value0 - mu * p.step * slope0, p.slope - mu * slope0};
  };
  auto finish = [&](const Sample& at, LineSearchOutcome outcome) {
    result.step = at.step;
    result.value = at.value;
    result.slope = at.slope;
    result.outcome = outcome;
    return result;
  };

  Interval interval;
  interval.lower = interval.upper = Sample{0, value0, slope0};
  bool first_stage = true;
  double width = options.step_max - options.step_min;
  double previous_width = 2 * width;
  double step = std::clamp(initial_step, options.step_min, options.step_max);
  for (int evaluation = 1;; ++evaluation) {
    Sample trial{step, 0, 0};
    phi(step, trial.value, trial.slope);
    result.evaluations = evaluation;
    if (!std::isfinite(trial.value) || !std::isfinite(trial.slope)) {
      trial.value = std::numeric_limits<double>::infinity();
      trial.slope = 0;
    }
    const bool sufficient = trial.value <= value0 + mu * step * slope0;  // eq. (1.1)
    if (sufficient && std::abs(trial.slope) <= eta * std::abs(slope0)) {    // eq. (1.2)
      return finish(trial, LineSearchOutcome::kStrongWolfe);
    }
    if (step == options.step_max && sufficient && trial.slope < mu * slope0) {
      return finish(trial, LineSearchOutcome::kStepMax);
    }
    if (step == options.step_min && (!sufficient || trial.slope >= mu * slope0)) {
      return finish(trial, LineSearchOutcome::kStepMin);
    }
    if (evaluation >= options.max_evaluations) return finish(interval.lower, LineSearchOutcome::kMaxEvaluations);
    if (first_stage && sufficient && trial.slope >= mu * slope0) first_stage = false;

    if (!std::isfinite(trial.value)) {
      // No value to interpolate: halve the way back to the best step.
      interval.upper = trial;
      interval.bracketed = true;
      step = 0.5 * (interval.lower.step + trial.step);
    } else {
      const Sample l = first_stage ? psi(interval.lower) : interval.lower;
      const Sample u = first_stage ? psi(interval.upper) : interval.upper;
      const Sample t = first_stage ? psi(trial) : trial;
      const double previous_lower = interval.lower.step;
      step = next_trial(l, u, t, interval.bracketed, options);
      update_interval(l, t, trial, interval);
      const double low = std::min(interval.lower.step, interval.upper.step);
      const double high = std::max(interval.lower.step, interval.upper.step);
      if (interval.bracketed) {
        if (high - low >= kShrink * previous_width) step = low + 0.5 * (high - low);
        previous_width = width;
        width = high - low;
        if (width <= options.relative_interval_tolerance * high) {
          return finish(interval.lower, LineSearchOutcome::kIntervalTolerance);
        }
      } else {
        // Before a minimiser is bracketed: delta_min to delta_max times the last advance beyond alpha_t (sec. 4).
        const double last = trial.step - previous_lower;
        step = std::clamp(step, trial.step + kExtrapolateMin * last, trial.step + kExtrapolateMax * last);
      }
    }
    step = std::clamp(step, options.step_min, options.step_max);
    if (interval.bracketed) {
      const double low = std::min(interval.lower.step, interval.upper.step);
      const double high = std::max(interval.lower.step, interval.upper.step);
      if (!(step > low && step < high)) return finish(interval.lower, LineSearchOutcome::kIntervalTolerance);
    }
  }
}

}  // namespace recal
