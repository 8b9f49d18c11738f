//! Limited-memory BFGS for smooth unconstrained minimization, following
//! L-BFGS-B (Byrd, Lu, Nocedal, Zhu 1995; version 3.0, the code behind
//! scipy's `fmin_l_bfgs_b`) on a problem without bounds, so that a caller
//! that copies a Python reference (pyFM fits its functional maps this way)
//! stops where the reference stops rather than at the exact minimizer.
//!
//! Without bounds, L-BFGS-B's generalized Cauchy point and subspace
//! minimization reduce to the quasi-Newton step `d = -H g`, with `H` the
//! limited-memory inverse Hessian (initial scaling `s^T y / y^T y` of the
//! newest pair), which the two-loop recursion computes. The facts kept from
//! L-BFGS-B:
//! - the first step length is `min(1 / |d|, 1e10)`, every later one starts
//!   at 1;
//! - the line search is Moré and Thuente's (MINPACK-2 `dcsrch`) with
//!   `ftol = 1e-3`, `gtol = 0.9`, `xtol = 0.1`, `stpmin = 0`,
//!   `stpmax = 1e10`; its warnings accept the last trial point;
//! - a pair is stored only if `s^T y > eps * (-g^T s)`;
//! - a failed line search (ascent direction, or more than
//!   `max_line_search` evaluations) restarts from the steepest descent with
//!   an empty memory, and is fatal when the memory was already empty;
//! - after each iteration: the iteration and evaluation limits, then
//!   `max |g_i| <= pgtol`, then
//!   `(f_old - f) <= factr * eps * max(|f_old|, |f|, 1)`.

/// Stopping rules and memory; the defaults are scipy's `fmin_l_bfgs_b`
/// (m 10, factr 1e7, pgtol 1e-5, maxiter and maxfun 15000, maxls 20).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LbfgsOptions {
    /// Number of stored correction pairs (`m`).
    pub memory: usize,
    /// Stop when the relative decrease of f in one iteration is at most
    /// `factr` times the machine epsilon.
    pub factr: f64,
    /// Stop when the largest gradient component is at most this.
    pub pgtol: f64,
    /// Stop after this many iterations.
    pub max_iterations: usize,
    /// Stop after an iteration that brings the evaluations above this.
    pub max_evaluations: usize,
    /// Most function evaluations in one line search.
    pub max_line_search: usize,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        LbfgsOptions {
            memory: 10,
            factr: 1e7,
            pgtol: 1e-5,
            max_iterations: 15000,
            max_evaluations: 15000,
            max_line_search: 20,
        }
    }
}

/// Why [`minimize`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LbfgsStop {
    /// `max |g_i| <= pgtol`.
    Gradient,
    /// The relative decrease of f fell below `factr * eps`.
    RelativeReduction,
    /// `max_iterations` reached.
    Iterations,
    /// `max_evaluations` exceeded.
    Evaluations,
    /// The line search failed from the steepest-descent direction (L-BFGS-B's
    /// "abnormal termination in line search"); `x` is the last accepted point.
    LineSearch,
    /// f or the gradient is not finite at the start.
    NonFinite,
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct LbfgsResult {
    /// The last accepted point.
    pub x: Vec<f64>,
    /// f at `x`.
    pub f: f64,
    /// Completed iterations (accepted line searches).
    pub iterations: usize,
    /// Evaluations of f and its gradient, the initial one included.
    pub evaluations: usize,
    /// The rule that stopped it.
    pub stop: LbfgsStop,
}

const STEP_MAX: f64 = 1e10;
const LS_FTOL: f64 = 1e-3;
const LS_GTOL: f64 = 0.9;
const LS_XTOL: f64 = 0.1;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn max_abs(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Minimize f from `x0`. `fg(x, grad)` returns f(x) and writes its gradient
/// into `grad` (same length as `x0`). A gradient component that is always 0
/// keeps its variable at its `x0` value (pyFM fixes a column of C so).
pub fn minimize<F>(mut fg: F, x0: &[f64], opts: &LbfgsOptions) -> LbfgsResult
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    let n = x0.len();
    let mut x = x0.to_vec();
    let mut g = vec![0.0; n];
    let mut f = fg(&x, &mut g);
    let mut evaluations = 1;
    let result = |x: Vec<f64>, f, iterations, evaluations, stop| LbfgsResult {
        x,
        f,
        iterations,
        evaluations,
        stop,
    };
    if !f.is_finite() || g.iter().any(|v| !v.is_finite()) {
        return result(x, f, 0, evaluations, LbfgsStop::NonFinite);
    }
    if max_abs(&g) <= opts.pgtol {
        return result(x, f, 0, evaluations, LbfgsStop::Gradient);
    }
    let memory = opts.memory.max(1);
    // (s, y, s^T y), oldest first.
    let mut pairs: std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)> =
        std::collections::VecDeque::with_capacity(memory);
    let mut iterations = 0usize;
    let mut x_trial = vec![0.0; n];
    let mut g_trial = vec![0.0; n];
    loop {
        let d = direction(&g, &pairs);
        let d_norm = dot(&d, &d).sqrt();
        let step_0 = if iterations == 0 {
            (1.0 / d_norm).min(STEP_MAX)
        } else {
            1.0
        };
        let gd_0 = dot(&g, &d);
        let mut ls_evaluations = 0usize;
        let searched = if gd_0 < 0.0 {
            let mut search = LineSearch::start(f, gd_0, step_0);
            let mut step = step_0;
            loop {
                if ls_evaluations >= opts.max_line_search {
                    break None;
                }
                for i in 0..n {
                    x_trial[i] = x[i] + step * d[i];
                }
                let f_trial = fg(&x_trial, &mut g_trial);
                ls_evaluations += 1;
                let gd = dot(&g_trial, &d);
                match search.next(step, f_trial, gd) {
                    Some(next) => step = next,
                    None => break Some((step, f_trial, gd)),
                }
            }
        } else {
            None
        };
        evaluations += ls_evaluations;
        let Some((step, f_new, gd_new)) = searched else {
            // x, g and f still hold the last accepted point.
            if pairs.is_empty() {
                return result(x, f, iterations, evaluations, LbfgsStop::LineSearch);
            }
            pairs.clear();
            continue;
        };
        let s: Vec<f64> = (0..n).map(|i| x_trial[i] - x[i]).collect();
        let y: Vec<f64> = (0..n).map(|i| g_trial[i] - g[i]).collect();
        let sy = (gd_new - gd_0) * step;
        let f_old = f;
        std::mem::swap(&mut x, &mut x_trial);
        std::mem::swap(&mut g, &mut g_trial);
        f = f_new;
        iterations += 1;
        if sy > f64::EPSILON * (-gd_0 * step) {
            if pairs.len() == memory {
                pairs.pop_front();
            }
            pairs.push_back((s, y, sy));
        }
        if iterations >= opts.max_iterations {
            return result(x, f, iterations, evaluations, LbfgsStop::Iterations);
        }
        if evaluations > opts.max_evaluations {
            return result(x, f, iterations, evaluations, LbfgsStop::Evaluations);
        }
        if max_abs(&g) <= opts.pgtol {
            return result(x, f, iterations, evaluations, LbfgsStop::Gradient);
        }
        let scale = f_old.abs().max(f.abs()).max(1.0);
        if f_old - f <= opts.factr * f64::EPSILON * scale {
            return result(x, f, iterations, evaluations, LbfgsStop::RelativeReduction);
        }
    }
}

/// `-H g` by the two-loop recursion, `H_0 = (s^T y / y^T y) I` of the newest
/// pair (the identity with no pair).
fn direction(g: &[f64], pairs: &std::collections::VecDeque<(Vec<f64>, Vec<f64>, f64)>) -> Vec<f64> {
    let mut q = g.to_vec();
    let mut alphas = Vec::with_capacity(pairs.len());
    for (s, y, sy) in pairs.iter().rev() {
        let a = dot(s, &q) / sy;
        for (qi, yi) in q.iter_mut().zip(y) {
            *qi -= a * yi;
        }
        alphas.push(a);
    }
    if let Some((_, y, sy)) = pairs.back() {
        let gamma = sy / dot(y, y);
        q.iter_mut().for_each(|v| *v *= gamma);
    }
    for ((s, y, sy), a) in pairs.iter().zip(alphas.iter().rev()) {
        let b = dot(y, &q) / sy;
        for (qi, si) in q.iter_mut().zip(s) {
            *qi += (a - b) * si;
        }
    }
    q.iter_mut().for_each(|v| *v = -*v);
    q
}

/// Moré-Thuente line search (MINPACK-2 `dcsrch`) on `phi(stp) = f(x + stp d)`,
/// for `stp` in `[0, STEP_MAX]`.
struct LineSearch {
    bracketed: bool,
    stage_one: bool,
    f_init: f64,
    g_test: f64,
    width: f64,
    width_prev: f64,
    /// Best step so far and its value and derivative.
    stx: f64,
    fx: f64,
    gx: f64,
    /// The other end of the interval.
    sty: f64,
    fy: f64,
    gy: f64,
    st_min: f64,
    st_max: f64,
    g_init: f64,
}

impl LineSearch {
    /// `f0`, `g0`: phi and phi' at 0 (`g0 < 0`); `step`: the first trial.
    fn start(f0: f64, g0: f64, step: f64) -> Self {
        let width = STEP_MAX;
        LineSearch {
            bracketed: false,
            stage_one: true,
            f_init: f0,
            g_test: LS_FTOL * g0,
            width,
            width_prev: width / 0.5,
            stx: 0.0,
            fx: f0,
            gx: g0,
            sty: 0.0,
            fy: f0,
            gy: g0,
            st_min: 0.0,
            st_max: step + 4.0 * step,
            g_init: g0,
        }
    }

    /// No progress is possible once bracketed: `step` at or outside the
    /// interval, or the interval below `xtol` relative width.
    fn stuck(&self, step: f64) -> bool {
        self.bracketed
            && (step <= self.st_min
                || step >= self.st_max
                || self.st_max - self.st_min <= LS_XTOL * self.st_max)
    }

    /// Given phi and phi' at the trial `step`, the next trial, or `None` when
    /// `step` is accepted (convergence or one of dcsrch's warnings).
    fn next(&mut self, step: f64, f: f64, g: f64) -> Option<f64> {
        let f_test = self.f_init + step * self.g_test;
        if self.stage_one && f <= f_test && g >= 0.0 {
            self.stage_one = false;
        }
        let warn = self.stuck(step)
            || (step == STEP_MAX && f <= f_test && g <= self.g_test)
            || (step == 0.0 && (f > f_test || g >= self.g_test));
        let converged = f <= f_test && g.abs() <= LS_GTOL * (-self.g_init);
        if warn || converged || !f.is_finite() || !g.is_finite() {
            return None;
        }
        let mut stp = step;
        if self.stage_one && f <= self.fx && f > f_test {
            // The modified function psi(stp) = phi(stp) - stp * g_test while
            // the decrease is not yet sufficient.
            let gt = self.g_test;
            let mut fxm = self.fx - self.stx * gt;
            let mut fym = self.fy - self.sty * gt;
            let mut gxm = self.gx - gt;
            let mut gym = self.gy - gt;
            self.step_interval(
                &mut fxm,
                &mut gxm,
                &mut fym,
                &mut gym,
                &mut stp,
                f - step * gt,
                g - gt,
            );
            self.fx = fxm + self.stx * gt;
            self.fy = fym + self.sty * gt;
            self.gx = gxm + gt;
            self.gy = gym + gt;
        } else {
            let (mut fx, mut gx, mut fy, mut gy) = (self.fx, self.gx, self.fy, self.gy);
            self.step_interval(&mut fx, &mut gx, &mut fy, &mut gy, &mut stp, f, g);
            (self.fx, self.gx, self.fy, self.gy) = (fx, gx, fy, gy);
        }
        if self.bracketed {
            if (self.sty - self.stx).abs() >= 0.66 * self.width_prev {
                stp = self.stx + 0.5 * (self.sty - self.stx);
            }
            self.width_prev = self.width;
            self.width = (self.sty - self.stx).abs();
        }
        if self.bracketed {
            self.st_min = self.stx.min(self.sty);
            self.st_max = self.stx.max(self.sty);
        } else {
            self.st_min = stp + 1.1 * (stp - self.stx);
            self.st_max = stp + 4.0 * (stp - self.stx);
        }
        stp = stp.clamp(0.0, STEP_MAX);
        if self.stuck(stp) {
            stp = self.stx;
        }
        Some(stp)
    }

    /// MINPACK-2 `dcstep`: update the interval (stx, sty) with the trial
    /// (stp, fp, dp) and put the next trial into `stp`, safeguarded in
    /// `[st_min, st_max]`. `fx`..`gy` are the (possibly modified) values at
    /// the ends.
    #[allow(clippy::too_many_arguments)]
    fn step_interval(
        &mut self,
        fx: &mut f64,
        dx: &mut f64,
        fy: &mut f64,
        dy: &mut f64,
        stp: &mut f64,
        fp: f64,
        dp: f64,
    ) {
        let (stx, sty, st) = (self.stx, self.sty, *stp);
        let (stpmin, stpmax) = (self.st_min, self.st_max);
        let sgnd = dp * (*dx / dx.abs());
        let stpf;
        if fp > *fx {
            // A higher value: the minimum is bracketed.
            let theta = 3.0 * (*fx - fp) / (st - stx) + *dx + dp;
            let r = cubic_ratio(theta, *dx, dp, st < stx);
            let stpc = stx + r * (st - stx);
            let stpq = stx + ((*dx / ((*fx - fp) / (st - stx) + *dx)) / 2.0) * (st - stx);
            stpf = if (stpc - stx).abs() < (stpq - stx).abs() {
                stpc
            } else {
                stpc + (stpq - stpc) / 2.0
            };
            self.bracketed = true;
        } else if sgnd < 0.0 {
            // A lower value and derivatives of opposite signs: bracketed.
            let theta = 3.0 * (*fx - fp) / (st - stx) + *dx + dp;
            let r = cubic_ratio(theta, dp, *dx, st > stx);
            let stpc = st + r * (stx - st);
            let stpq = st + (dp / (dp - *dx)) * (stx - st);
            stpf = if (stpc - st).abs() > (stpq - st).abs() {
                stpc
            } else {
                stpq
            };
            self.bracketed = true;
        } else if dp.abs() < dx.abs() {
            // A lower value, same signs, the derivative decreases in size.
            let theta = 3.0 * (*fx - fp) / (st - stx) + *dx + dp;
            let s = theta.abs().max(dx.abs()).max(dp.abs());
            let mut gamma = s * ((theta / s).powi(2) - (*dx / s) * (dp / s)).max(0.0).sqrt();
            if st > stx {
                gamma = -gamma;
            }
            let p = (gamma - dp) + theta;
            let q = (gamma + (*dx - dp)) + gamma;
            let r = p / q;
            let stpc = if r < 0.0 && gamma != 0.0 {
                st + r * (stx - st)
            } else if st > stx {
                stpmax
            } else {
                stpmin
            };
            let stpq = st + (dp / (dp - *dx)) * (stx - st);
            if self.bracketed {
                let mut v = if (stpc - st).abs() < (stpq - st).abs() {
                    stpc
                } else {
                    stpq
                };
                v = if st > stx {
                    v.min(st + 0.66 * (sty - st))
                } else {
                    v.max(st + 0.66 * (sty - st))
                };
                stpf = v;
            } else {
                let v = if (stpc - st).abs() > (stpq - st).abs() {
                    stpc
                } else {
                    stpq
                };
                stpf = v.min(stpmax).max(stpmin);
            }
        } else if self.bracketed {
            // A lower value, same signs, the derivative does not decrease.
            let theta = 3.0 * (fp - *fy) / (sty - st) + *dy + dp;
            let r = cubic_ratio(theta, dp, *dy, st > sty);
            stpf = st + r * (sty - st);
        } else if st > stx {
            stpf = stpmax;
        } else {
            stpf = stpmin;
        }
        if fp > *fx {
            self.sty = st;
            *fy = fp;
            *dy = dp;
        } else {
            if sgnd < 0.0 {
                self.sty = stx;
                *fy = *fx;
                *dy = *dx;
            }
            self.stx = st;
            *fx = fp;
            *dx = dp;
        }
        *stp = stpf;
    }
}

/// The ratio `r` of MINPACK-2 `dcstep`'s cubic step between a trial with
/// derivative `d_a` and one with `d_b` (`theta` from their values and
/// derivatives): `gamma = s sqrt((theta / s)^2 - (d_a / s) (d_b / s))`,
/// `s` the largest of |theta|, |d_a|, |d_b| (so nothing overflows), negated
/// when `flip` (which way the step goes), and
/// `r = ((gamma - d_a) + theta) / (((gamma - d_a) + gamma) + d_b)`, in
/// MINPACK's order of operations.
fn cubic_ratio(theta: f64, d_a: f64, d_b: f64, flip: bool) -> f64 {
    let s = theta.abs().max(d_a.abs()).max(d_b.abs());
    let mut gamma = s * ((theta / s).powi(2) - (d_a / s) * (d_b / s)).sqrt();
    if flip {
        gamma = -gamma;
    }
    let p = (gamma - d_a) + theta;
    let q = ((gamma - d_a) + gamma) + d_b;
    p / q
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's function in 2-D and its gradient.
    fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
        let (a, b) = (x[0], x[1]);
        g[0] = -2.0 * (1.0 - a) - 400.0 * a * (b - a * a);
        g[1] = 200.0 * (b - a * a);
        (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
    }

    #[test]
    fn it_finds_the_rosenbrock_minimum() {
        let opts = LbfgsOptions {
            factr: 10.0,
            pgtol: 1e-10,
            ..Default::default()
        };
        let r = minimize(rosenbrock, &[-1.2, 1.0], &opts);
        assert!(
            (r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] - 1.0).abs() < 1e-6,
            "{r:?}"
        );
        assert!(r.f < 1e-12, "{r:?}");
    }

    #[test]
    fn it_minimizes_a_quadratic_and_keeps_zero_gradient_variables() {
        // f = 1/2 x^T Q x - b^T x on the free variables 0..4; variable 4 has
        // a zero gradient and must stay where it starts.
        let q = [
            [4.0, 1.0, 0.0, 0.5],
            [1.0, 3.0, 0.2, 0.0],
            [0.0, 0.2, 2.0, 0.3],
            [0.5, 0.0, 0.3, 1.0],
        ];
        let b = [1.0, -2.0, 0.5, 3.0];
        let fg = |x: &[f64], g: &mut [f64]| {
            let mut f = 0.0;
            for i in 0..4 {
                let qx: f64 = (0..4).map(|j| q[i][j] * x[j]).sum();
                g[i] = qx - b[i];
                f += 0.5 * x[i] * qx - b[i] * x[i];
            }
            g[4] = 0.0;
            f
        };
        let opts = LbfgsOptions {
            pgtol: 1e-12,
            factr: 0.0,
            ..Default::default()
        };
        let r = minimize(fg, &[0.0, 0.0, 0.0, 0.0, 7.5], &opts);
        assert_eq!(r.x[4], 7.5);
        let mut g = [0.0; 5];
        fg(&r.x, &mut g);
        // With no tolerance, it runs until f no longer decreases in floating
        // point (a gradient ~ sqrt(eps) on this unit-scale quadratic).
        assert!(max_abs(&g) <= 1e-6, "gradient {g:?} ({:?})", r.stop);
    }

    #[test]
    fn the_default_tests_stop_before_the_exact_minimum() {
        // A badly scaled quadratic: factr 1e7 stops once the relative
        // decrease is below ~2e-9, leaving a small but nonzero gradient.
        let scales: Vec<f64> = (0..20).map(|i| 1.0 + i as f64 * 3.0).collect();
        let fg = |x: &[f64], g: &mut [f64]| {
            let mut f = 10.0;
            for i in 0..x.len() {
                g[i] = scales[i] * (x[i] - 1.0);
                f += 0.5 * scales[i] * (x[i] - 1.0).powi(2);
            }
            f
        };
        let r = minimize(fg, &[0.0; 20], &LbfgsOptions::default());
        assert!(matches!(
            r.stop,
            LbfgsStop::RelativeReduction | LbfgsStop::Gradient
        ));
        assert!(r.x.iter().all(|v| (v - 1.0).abs() < 1e-3), "{:?}", r.x);
        assert!(r.evaluations > r.iterations);
    }

    #[test]
    fn a_stationary_start_stops_at_once() {
        let r = minimize(
            |x: &[f64], g: &mut [f64]| {
                g[0] = 0.0;
                x[0]
            },
            &[3.0],
            &LbfgsOptions::default(),
        );
        assert_eq!(
            (r.iterations, r.evaluations, r.stop),
            (0, 1, LbfgsStop::Gradient)
        );
    }

    #[test]
    fn an_unbounded_function_stops_without_panicking() {
        // f = -x is unbounded below: the line search keeps extrapolating
        // up to its step bound; the run must end with a finite point.
        let r = minimize(
            |x: &[f64], g: &mut [f64]| {
                g[0] = -1.0;
                -x[0]
            },
            &[0.0],
            &LbfgsOptions {
                max_iterations: 50,
                ..Default::default()
            },
        );
        assert!(r.x[0].is_finite() && r.x[0] > 0.0, "{r:?}");
    }
}
