#pragma once
// More-Thuente line search (More & Thuente 1994, "Line search algorithms with guaranteed sufficient decrease").
//
// Along a descent direction, phi(alpha) is the objective at step alpha and phi'(alpha) its slope. The search looks
// for a step in [step_min, step_max] that satisfies the strong Wolfe conditions
//   phi(alpha) <= phi(0) + mu alpha phi'(0)     (sufficient decrease, the paper's eq. (1.1))
//   |phi'(alpha)| <= eta |phi'(0)|             (curvature, eq. (1.2))
// It keeps an interval of uncertainty [alpha_l, alpha_u] (sec. 2): in its first stage on the auxiliary function
// psi(alpha) = phi(alpha) - phi(0) - mu alpha phi'(0), once a step with psi <= 0 and phi' >= mu phi'(0) was seen on
// phi itself. Trial steps come from the cubic, quadratic and secant interpolants of sec. 4 (its cases 1-4), with
// the safeguards that make the interval shrink: before a minimiser is bracketed the next trial lies 1.1 to 4 times
// the last advance (alpha_t - alpha_l) beyond alpha_t, in case 3 at most 0.66 of the way to alpha_u, and two trials
// that did not shrink the interval by a factor 0.66 are followed by bisection.
//
// Thread-safety: a plain function; phi is called from the calling thread only.

#include <functional>

namespace recal {

struct LineSearchOptions {
  double sufficient_decrease = 1e-4;  ///< mu in (0, 1)
  double curvature = 0.9;             ///< eta in [mu, 1)
  double step_min = 0;                ///< lower bound of alpha (>= 0)
  double step_max = 1;                ///< upper bound of alpha (> step_min): the longest step taken
  /// The search ends when the interval of uncertainty is narrower than this fraction of its upper end.
  double relative_interval_tolerance = 1e-6;
  int max_evaluations = 10;  ///< evaluations of phi (at least 1)

  /// Throws recal::Error (kUsage) for values outside the ranges above.
  void validate() const;
};

enum class LineSearchOutcome {
  kStrongWolfe,        ///< both conditions hold at the step returned
  kStepMax,            ///< step_max satisfies sufficient decrease and phi still falls there faster than mu phi'(0)
  kStepMin,            ///< at step_min phi has not decreased sufficiently or no longer falls: no acceptable step
  kIntervalTolerance,  ///< the interval of uncertainty became too narrow: the best step seen is returned
  kMaxEvaluations,     ///< the evaluation budget ran out: the best step seen is returned
  kNotDescent,         ///< phi'(0) >= 0: no step is taken
};

struct LineSearchResult {
  double step = 0;   ///< alpha returned (0: no step)
  double value = 0;  ///< phi(step)
  double slope = 0;  ///< phi'(step)
  int evaluations = 0;
  LineSearchOutcome outcome = LineSearchOutcome::kNotDescent;
};

/// phi(alpha) and phi'(alpha).
using LineSearchFunction = std::function<void(double step, double& value, double& slope)>;

/// Searches from `initial_step` (clamped to [step_min, step_max]) given phi(0) = value0 and phi'(0) = slope0.
/// The step returned is the last trial when a termination test held at it (kStrongWolfe, kStepMax, kStepMin), else
/// the lowest step in the sense of the search (alpha_l). A non-finite phi counts as an infinitely high value.
LineSearchResult more_thuente_line_search(const LineSearchFunction& phi, double value0, double slope0,
                                          double initial_step, const LineSearchOptions& options);

}  // namespace recal
