// The damping ratio of one mode from its free response. w(t) sampled every dt_s is fitted by
// the free response of w'' + 2 xi omega w' + omega^2 w = 0 from free initial conditions about
// w's rest value (where it ends: the other modes and the nonlinearity leave a small static part):
//   min over (omega, xi, w0, v0) of sum_k (w_k - rest - [1 0] Phi^k [w0 v0]^T)^2,
//   Phi = exp([0 1; -omega^2 -2 xi omega] dt).
// Separable: for given (omega, xi) the rest is linear least squares, and Levenberg-Marquardt
// runs on (omega, xi) only. The signal itself is fitted, not its derivatives: differencing
// twice amplifies what rides on w (the release's fast transient, the wire's quantization) by
// 1 / dt^2, and a fit of w'' = -a w - b w' moved by up to 0.25 in xi when its window moved by
// a few milliseconds (README "Measuring a damping ratio").
#pragma once

#include <vector>

namespace flex::scenarios {

struct ModeFit {
  double damping_ratio = 0.0, natural_frequency_rad_per_s = 0.0;
  double rms_residual = 0.0;  // of the fit, in w's units
  int iterations = 0;
  bool converged = false;
};

// initial_*: where the search starts (the design's values). Needs at least 8 samples.
ModeFit fit_free_response(const std::vector<double>& w, double rest, double dt_s, double initial_omega_rad_per_s,
                          double initial_damping_ratio);

}  // namespace flex::scenarios
