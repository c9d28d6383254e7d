//! One-dimensional searches on an interval (the ball placement's best strike instant, the
//! extremes of a grip-driven run on its continuous solution).

/// Brent's search (parabolic interpolation safeguarded by golden sections; Brent 1973,
/// *Algorithms for Minimization without Derivatives*, ch. 5) for the largest value of `f`
/// on `[lo, hi]`, started at `x` inside it (or at an end) with the bracket's ends as the two
/// earlier points, so that its first step can be the parabola through the three. `f` may be
/// a cache: the search asks for `x`, `lo` and `hi` again. Stops when the bracket is at most
/// `tol` long; a non-finite value (minus infinity: a failed evaluation) forces golden steps.
/// Returns the best point and its value.
pub fn brent_maximise(
    mut f: impl FnMut(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    x: f64,
    tol: f64,
) -> (f64, f64) {
    const C: f64 = 0.381_966_011_250_105_1; // 2 - golden ratio
                                            // Minimise the negative.
    let mut value = |t: f64| -f(t);
    // Brent stops at max(x - a, b - x) <= 2 tol1, so the bracket is at most 4 tol1.
    let tol1 = 0.25 * tol;
    let (mut x, mut fx) = (x, value(x));
    let (f_lo, f_hi) = (value(lo), value(hi));
    let ((mut w, mut fw), (mut v, mut fv)) = if f_lo < f_hi {
        ((lo, f_lo), (hi, f_hi))
    } else {
        ((hi, f_hi), (lo, f_lo))
    };
    if fw < fx {
        // An end is better than the start: start there (the bracket stays).
        std::mem::swap(&mut x, &mut w);
        std::mem::swap(&mut fx, &mut fw);
    }
    // `e`: the step before last; the bracket's length lets the first step be parabolic.
    let mut e: f64 = hi - lo;
    let mut d: f64 = 0.0;
    // Brent's method converges in far fewer; the cap only guards against a pathology.
    for _ in 0..100 {
        let xm = 0.5 * (lo + hi);
        if (x - xm).abs() <= 2.0 * tol1 - 0.5 * (hi - lo) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 && fx.is_finite() && fw.is_finite() && fv.is_finite() {
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            let mut p = (x - v) * q0 - (x - w) * r;
            let mut q = 2.0 * (q0 - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (lo - x) && p < q * (hi - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - lo < 2.0 * tol1 || hi - u < 2.0 * tol1 {
                    d = tol1.copysign(xm - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= xm { lo - x } else { hi - x };
            d = C * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = value(u);
        if fu <= fx {
            if u >= x {
                lo = x;
            } else {
                hi = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                lo = u;
            } else {
                hi = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

#[cfg(test)]
mod tests {
    use super::brent_maximise;

    /// Runs the search and returns the point, the value and the number of evaluations.
    fn run(f: impl Fn(f64) -> f64, lo: f64, hi: f64, x: f64, tol: f64) -> (f64, f64, usize) {
        let mut n = 0;
        let (t, v) = brent_maximise(
            |t| {
                n += 1;
                f(t)
            },
            lo,
            hi,
            x,
            tol,
        );
        (t, v, n)
    }

    /// Evaluations a golden-section search needs to shrink `[0, 1]` to `tol`.
    fn golden_evaluations(tol: f64) -> usize {
        2 + (tol.ln() / 0.618_033_988_749_894_8_f64.ln()).ceil() as usize
    }

    #[test]
    fn brent_finds_a_parabola_s_maximum_to_the_tolerance_in_fewer_evaluations_than_golden_section()
    {
        let tol = 1e-4;
        let (t, v, n) = run(|t| 2.0 - (t - 0.3).powi(2), 0.0, 1.0, 0.5, tol);
        assert!((t - 0.3).abs() <= tol, "t = {t}");
        assert!((v - 2.0).abs() <= 1e-8, "v = {v}");
        // 3 starting evaluations; the first parabola is exact, then tolerance-sized probes.
        assert!(
            n < golden_evaluations(tol) / 2,
            "{n} evaluations, golden {}",
            golden_evaluations(tol)
        );
    }

    #[test]
    fn brent_finds_a_smooth_maximum_and_a_kink_to_the_tolerance() {
        let tol = 1e-5;
        let (t, _, n) = run(f64::sin, 0.0, 3.0, 1.0, tol);
        assert!(
            (t - std::f64::consts::FRAC_PI_2).abs() <= tol,
            "sin: t = {t}"
        );
        assert!(n < golden_evaluations(tol / 3.0), "sin: {n} evaluations");
        // Not differentiable at the maximum: golden steps take over.
        let (t, _, n) = run(|t| -(t - 0.7).abs(), 0.0, 1.0, 0.5, tol);
        assert!((t - 0.7).abs() <= tol, "kink: t = {t}");
        assert!(n <= 3 * golden_evaluations(tol), "kink: {n} evaluations");
    }

    #[test]
    fn brent_avoids_failed_evaluations_and_finds_a_maximum_at_an_end() {
        let tol = 1e-5;
        // Minus infinity (a failed strike) beyond 0.8.
        let f = |t: f64| {
            if t > 0.8 {
                f64::NEG_INFINITY
            } else {
                -(t - 0.6).powi(2)
            }
        };
        let (t, _, _) = run(f, 0.0, 1.0, 0.9, tol);
        assert!((t - 0.6).abs() <= tol, "t = {t}");
        // Rising to the end of the bracket.
        let (t, v, _) = run(|t| t, 0.0, 1.0, 0.5, tol);
        assert!(1.0 - t <= tol && 1.0 - v <= tol, "t = {t}");
    }
}
