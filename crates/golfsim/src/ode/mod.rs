//! Time integration behind a small trait of our own.
//!
//! Every sub-model that evolves in time (ball flight, multibody swing, impact) implements
//! [`OdeSystem`] and is integrated by [`integrate`]: an explicit, adaptive, error-controlled
//! Dormand-Prince 5(4) method (Dormand & Prince 1980; Hairer, Norsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., section II.5) with its fourth-order continuous
//! extension for dense output (Shampine 1986) and event location on that continuous solution.
//!
//! Why our own stepper rather than diffsol: ball flight is a 7-state system evaluated millions
//! of times by the optimiser; a monomorphised stepper on slices with its scratch allocated once
//! per solve keeps one carry under ten microseconds (see `benches/flight.rs`), and the root
//! finding is done on the interpolant we control.
//!
//! Stiff systems (the free-body impact's sticking cover, an overdamped flexible shaft) can use
//! the implicit, L-stable SDIRK4 method (module `sdirk`) behind the same trait, selected by
//! [`SolverOptions::method`].

use std::fmt;

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

mod exprk;
pub(crate) mod lu;
mod rosenbrock;
mod sdirk;

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Explicit Dormand-Prince 5(4) with Shampine's fourth-order dense output. The default:
    /// the fastest for non-stiff problems (the flight).
    #[default]
    DormandPrince45,
    /// Implicit, L-stable, stiffly accurate SDIRK of order 4 with an embedded order-3 error
    /// estimate (Hairer & Wanner II, Table IV.6.5), simplified Newton with a reused Jacobian,
    /// cubic Hermite dense output. For stiff problems.
    Sdirk4,
    /// Linearly implicit Rosenbrock-W method ROS34PW2 (Rang & Angermann 2005): four stages,
    /// order 3 with an embedded order-2 estimate, L-stable, valid with any approximation of
    /// the Jacobian (a W-method). No Newton iteration: one linear solve per stage, with the
    /// system's own structured solver ([`OdeSystem::prepare_w`]) or a dense Jacobian and LU.
    /// Cubic Hermite dense output.
    Ros34pw2,
    /// Exponential Runge-Kutta method of stiff order 4 (Hochbruck & Ostermann 2005, five
    /// stages) with an embedded estimate of stiff order 3, for systems whose stiff part is
    /// a low-rank linear map ([`OdeSystem::low_rank_w`]: the impact's contact, a flexible
    /// shaft's stiff elastic damping), integrated exactly through `phi` functions of an
    /// `r x r` matrix (`r` the rank, at most 32); without one it is an explicit
    /// Runge-Kutta method of order 4. Cubic Hermite dense output.
    ExpRk4,
}

/// Above this rate `|lambda|` [1/s] of its fastest mode a swing is integrated implicitly
/// (`auto`): the explicit method's stability limit `|h lambda| < 3.3` would then hold its step
/// under about 1.6 ms, the step the rigid golfer's swing needs for its accuracy.
pub const STIFF_RATE_PER_S: f64 = 2000.0;

/// An integrator choice that can depend on how stiff the system is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodChoice {
    /// Dormand-Prince 5(4) unless the system's fastest rate is above [`STIFF_RATE_PER_S`],
    /// then SDIRK4.
    #[default]
    Auto,
    /// Always the explicit Dormand-Prince 5(4).
    DormandPrince45,
    /// Always the implicit SDIRK4.
    Sdirk4,
    /// Always the Rosenbrock-W ROS34PW2 (with the system's structured `W` if it has one).
    Ros34pw2,
}

impl MethodChoice {
    /// The method for a system whose fastest rate `|lambda|` is `rate_per_s` [1/s].
    pub fn resolve(self, rate_per_s: f64) -> Method {
        match self {
            MethodChoice::DormandPrince45 => Method::DormandPrince45,
            MethodChoice::Sdirk4 => Method::Sdirk4,
            MethodChoice::Ros34pw2 => Method::Ros34pw2,
            MethodChoice::Auto if rate_per_s > STIFF_RATE_PER_S => Method::Sdirk4,
            MethodChoice::Auto => Method::DormandPrince45,
        }
    }
}

/// Which zero crossings of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventDirection {
    /// From negative to positive.
    Rising,
    /// From positive to negative.
    Falling,
    /// Either way.
    Either,
}

/// A first-order system `dy/dt = f(t, y)` with optional event (root) functions.
pub trait OdeSystem {
    /// Number of state variables.
    fn dimension(&self) -> usize;
    /// Evaluates `dydt = f(t, y)`.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// Number of event functions.
    fn event_count(&self) -> usize {
        0
    }
    /// Evaluates the event functions `g_i(t, y)`; an event fires where one crosses zero.
    fn events(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}
    /// Which crossings of event `index` count.
    fn event_direction(&self, _index: usize) -> EventDirection {
        EventDirection::Either
    }
    /// Whether event `index` stops the integration.
    fn event_terminal(&self, _index: usize) -> bool {
        true
    }
    /// Called after each accepted step; may modify `y` (for example a projection onto a
    /// constraint manifold). Returns true if it changed `y`.
    fn after_step(&mut self, _t: f64, _y: &mut [f64]) -> bool {
        false
    }
    /// Optional analytic Jacobian `df/dy` at `(t, y)` into `jac` (dimension x dimension), for
    /// the implicit method. Returns false (the default) if not provided: the solver then uses
    /// forward differences, one evaluation per column.
    fn jacobian(&mut self, _t: f64, _y: &[f64], _jac: &mut DMatrix<f64>) -> bool {
        false
    }
    /// For the Rosenbrock-W method: prepares the system's own solver of
    /// `(I - h_gamma J) x = b` for an approximation `J` of the Jacobian at `(t, y)` (any
    /// approximation keeps the method's order; it must capture the stiff eigenvalues for
    /// stability). Called at the start of each step, right after `rhs(t, y, ..)` at the same
    /// arguments. Returns false (the default) if the system has no such solver: the method
    /// then uses a dense Jacobian ([`Self::jacobian`] or forward differences) and an LU.
    fn prepare_w(&mut self, _t: f64, _y: &[f64]) -> bool {
        false
    }
    /// Solves `(I - h_gamma J) x = b` in place (`b` becomes `x`) with the `J` of the last
    /// [`Self::prepare_w`] that returned true.
    fn solve_w(&mut self, _h_gamma: f64, _b: &mut [f64]) {}
    /// The `J` of the last [`Self::prepare_w`] that returned true as a low-rank product, for
    /// the exponential integrator; `None` (the default) if it has no such form.
    fn low_rank_w(&self) -> Option<LowRankW<'_>> {
        None
    }
    /// The largest rank [`Self::low_rank_w`] can have (the exponential integrator sizes its
    /// `r x r` algebra by it); 3 by default (a contact).
    fn max_low_rank(&self) -> usize {
        3
    }
}

/// A Jacobian approximation `J = P Q` of rank `rank` that acts on the block
/// `y[offset..offset + len]` of the state only (zero elsewhere).
#[derive(Clone, Copy, Debug)]
pub struct LowRankW<'a> {
    /// First state index of the block.
    pub offset: usize,
    /// Length of the block.
    pub len: usize,
    /// Rank (at most the system's [`OdeSystem::max_low_rank`]).
    pub rank: usize,
    /// The columns of `P`, `len` entries each, one after the other.
    pub p: &'a [f64],
    /// The rows of `Q`, `len` entries each, one after the other.
    pub q: &'a [f64],
}

/// What the solver keeps of the solution besides its end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Record {
    /// Only the final state and the events.
    #[default]
    Nothing,
    /// `(t, y)` at every accepted step.
    Steps,
    /// The steps and the continuous interpolant of each, for [`Solution::interpolate`].
    Dense,
    /// The continuous interpolant of each step only (no samples): for a caller that reads
    /// the solution between steps and needs no step list (the impact's peak and history).
    Interpolant,
}

impl Record {
    /// Whether `(t, y)` samples are kept.
    fn samples(self) -> bool {
        matches!(self, Record::Steps | Record::Dense)
    }

    /// Whether each step's interpolant is kept.
    fn dense(self) -> bool {
        matches!(self, Record::Dense | Record::Interpolant)
    }
}

/// Integration options.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// Relative error tolerance per step. Default 1e-8.
    pub rtol: f64,
    /// Absolute error tolerance per step, in the state's units. Default 1e-10.
    pub atol: f64,
    /// First step [s]; `None` picks one from the problem (Hairer's heuristic).
    pub initial_step_s: Option<f64>,
    /// Largest step [s]. Default infinity.
    pub max_step_s: f64,
    /// Largest number of attempted steps before giving up. Default 1,000,000.
    pub max_steps: usize,
    /// What to record.
    pub record: Record,
    /// The integration method. Default [`Method::DormandPrince45`].
    pub method: Method,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            initial_step_s: None,
            max_step_s: f64::INFINITY,
            max_steps: 1_000_000,
            record: Record::Nothing,
            method: Method::DormandPrince45,
        }
    }
}

/// Why the integration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The requested end time was reached.
    EndTime,
    /// A terminal event fired.
    Event {
        /// Index of the event function.
        index: usize,
    },
}

/// One located event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventHit {
    /// Index of the event function.
    pub index: usize,
    /// Time of the zero crossing.
    pub t: f64,
    /// State at the zero crossing (from the continuous solution).
    pub y: Vec<f64>,
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SolverStats {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected steps.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations (those of finite-difference Jacobians included).
    pub rhs_evaluations: usize,
    /// Jacobian evaluations (implicit method only).
    pub jacobian_evaluations: usize,
    /// LU factorisations of the Newton iteration matrix (implicit method only).
    pub lu_factorisations: usize,
    /// Steps abandoned because the Newton iteration did not converge (implicit method only).
    pub newton_failures: usize,
}

/// A failed integration: what happened, when, and the state reached.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// The step size fell below what floating point can resolve at `t`.
    #[error(
        "integration failed at t = {t:.9} s: step size {step_s:.3e} s too small (state {y:?})"
    )]
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// Step size attempted.
        step_s: f64,
        /// State reached.
        y: Vec<f64>,
    },
    /// More than `max_steps` steps were attempted.
    #[error("integration failed at t = {t:.9} s: more than {max_steps} steps (state {y:?})")]
    MaxSteps {
        /// Time reached.
        t: f64,
        /// The limit.
        max_steps: usize,
        /// State reached.
        y: Vec<f64>,
    },
    /// The right-hand side or the initial state was not finite.
    #[error("integration failed at t = {t:.9} s: non-finite state or derivative (state {y:?})")]
    NonFinite {
        /// Time reached.
        t: f64,
        /// State reached.
        y: Vec<f64>,
    },
    /// Invalid arguments (tolerances, dimensions, times).
    #[error("invalid integration request: {0}")]
    InvalidRequest(String),
    /// Interpolation asked outside the recorded solution or without dense output.
    #[error("cannot interpolate at t = {t}: {why}")]
    Interpolation {
        /// Requested time.
        t: f64,
        /// The reason.
        why: &'static str,
    },
}

/// The continuous extension of the accepted steps: each step's start and length, and its
/// five coefficient vectors `r1..r5` (each of the state's dimension) back to back in one
/// buffer, so that recording a step allocates nothing once the buffer has grown.
#[derive(Clone, Debug, Default, PartialEq)]
struct DenseOutput {
    /// `(t0, h)` of each step.
    steps: Vec<(f64, f64)>,
    /// `5 n` coefficients per step.
    coefficients: Vec<f64>,
}

impl DenseOutput {
    fn push(&mut self, t0: f64, h: f64, coefficients: &[f64]) {
        self.steps.push((t0, h));
        self.coefficients.extend_from_slice(coefficients);
    }

    fn evaluate(&self, i: usize, t: f64, out: &mut [f64]) {
        let n = out.len();
        let (t0, h) = self.steps[i];
        let r = &self.coefficients[i * 5 * n..(i + 1) * 5 * n];
        evaluate_dense(r, n, (t - t0) / h, out);
    }

    /// Start and end of the covered span.
    fn span(&self) -> Option<(f64, f64)> {
        let (t0, _) = *self.steps.first()?;
        let (t1, h) = *self.steps.last()?;
        Some((t0, t1 + h))
    }
}

/// The result of an integration.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Final time (the end time or the time of the terminal event).
    pub t: f64,
    /// Final state.
    pub y: Vec<f64>,
    /// Why it stopped.
    pub stop: StopReason,
    /// Every event located, in time order (non-terminal ones included).
    pub events: Vec<EventHit>,
    /// Work counters.
    pub stats: SolverStats,
    /// `(t, y)` at the start and after every accepted step (with [`Record::Steps`] or
    /// [`Record::Dense`]); the last sample is the final state.
    pub samples: Vec<(f64, Vec<f64>)>,
    dense: DenseOutput,
}

impl Solution {
    /// The continuous solution at `t` (needs [`Record::Dense`] or [`Record::Interpolant`]); `t`
    /// within the integrated span.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> Result<(), SolverError> {
        let Some((start, end)) = self.dense.span() else {
            return Err(SolverError::Interpolation {
                t,
                why: "no dense output was recorded (use Record::Dense or Record::Interpolant)",
            });
        };
        let span_tol = 1e-12 * (1.0 + t.abs());
        if !(t >= start - span_tol && t <= end + span_tol) {
            return Err(SolverError::Interpolation {
                t,
                why: "outside the integrated time span",
            });
        }
        let steps = &self.dense.steps;
        let i = steps
            .partition_point(|&(t0, h)| t0 + h < t)
            .min(steps.len() - 1);
        self.dense.evaluate(i, t, out);
        Ok(())
    }

    /// Start and end of the time span covered by dense output, if recorded.
    pub fn dense_span(&self) -> Option<(f64, f64)> {
        self.dense.span()
    }
}

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: fifth-order weights minus fourth-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Shampine's dense-output coefficients.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

fn evaluate_dense(r: &[f64], n: usize, theta: f64, out: &mut [f64]) {
    let theta1 = 1.0 - theta;
    let (r1, rest) = r.split_at(n);
    let (r2, rest) = rest.split_at(n);
    let (r3, rest) = rest.split_at(n);
    let (r4, r5) = rest.split_at(n);
    for (i, o) in out[..n].iter_mut().enumerate() {
        *o = r1[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
    }
}

/// Scratch space of one solve, allocated once.
struct Work {
    n: usize,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    k: [Vec<f64>; 7],
    dense: Vec<f64>,
    g_old: Vec<f64>,
    g_new: Vec<f64>,
    g_probe: Vec<f64>,
    y_probe: Vec<f64>,
}

impl Work {
    fn new(n: usize, events: usize) -> Self {
        Self {
            n,
            y: vec![0.0; n],
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: std::array::from_fn(|_| vec![0.0; n]),
            dense: vec![0.0; 5 * n],
            g_old: vec![0.0; events],
            g_new: vec![0.0; events],
            g_probe: vec![0.0; events],
            y_probe: vec![0.0; n],
        }
    }

    fn fill_dense(&mut self, h: f64) {
        let n = self.n;
        let [k0, _, k2, k3, k4, k5, k6] = &self.k;
        let (r1, rest) = self.dense.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        for i in 0..n {
            let dy = self.y_new[i] - self.y[i];
            let bspl = h * k0[i] - dy;
            r1[i] = self.y[i];
            r2[i] = dy;
            r3[i] = bspl;
            r4[i] = dy - h * k6[i] - bspl;
            r5[i] =
                h * (D1 * k0[i] + D3 * k2[i] + D4 * k3[i] + D5 * k4[i] + D6 * k5[i] + D7 * k6[i]);
        }
    }
}

/// One entry of an error estimate over its weight `atol + rtol max(|y|, |y_new|)` (a zero
/// weight, possible with `atol = 0`, counts as the smallest positive one).
#[inline]
fn scaled(e: f64, y: f64, y_new: f64, options: &SolverOptions) -> f64 {
    let scale = options.atol + options.rtol * y.abs().max(y_new.abs());
    if scale > 0.0 {
        e / scale
    } else {
        e / f64::MIN_POSITIVE
    }
}

/// The scaled RMS norm of an error estimate `err` of the step from `y` to `y_new`
/// ([`scaled`] entry by entry).
fn error_norm(err: &[f64], y: &[f64], y_new: &[f64], options: &SolverOptions) -> f64 {
    let mut sum = 0.0;
    for ((e, a), b) in err.iter().zip(y).zip(y_new) {
        let q = scaled(*e, *a, *b, options);
        sum += q * q;
    }
    (sum / err.len().max(1) as f64).sqrt()
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn crosses(direction: EventDirection, g0: f64, g1: f64) -> bool {
    match direction {
        EventDirection::Rising => g0 < 0.0 && g1 >= 0.0,
        EventDirection::Falling => g0 > 0.0 && g1 <= 0.0,
        EventDirection::Either => (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0),
    }
}

/// An accepted step from `t` to `t_new`, `h` long (`t_new` is exactly the end time on the
/// last step).
#[derive(Clone, Copy, Debug)]
struct Accepted {
    t: f64,
    h: f64,
    t_new: f64,
    last: bool,
}

/// What a solve records as it goes (samples, dense steps, located events) and the
/// accepted-step bookkeeping shared by the steppers.
struct Trace {
    record: Record,
    /// Builds the step's interpolant into `Work::dense` from `Work::y`, `y_new`, `k` and `h`.
    fill_dense: fn(&mut Work, f64),
    /// The stage holding `f(t_new, y_new)` after an accepted step (first same as last).
    fsal: usize,
    samples: Vec<(f64, Vec<f64>)>,
    dense: DenseOutput,
    events: Vec<EventHit>,
}

impl Trace {
    /// An empty trace; with [`Record::Steps`] or [`Record::Dense`] it holds the sample
    /// `(t, y)`.
    fn new(record: Record, fill_dense: fn(&mut Work, f64), fsal: usize, t: f64, y: &[f64]) -> Self {
        let mut samples = Vec::new();
        if record.samples() {
            samples.push((t, y.to_vec()));
        }
        Self {
            record,
            fill_dense,
            fsal,
            samples,
            dense: DenseOutput::default(),
            events: Vec::new(),
        }
    }

    fn finish(&mut self, t: f64, y: Vec<f64>, stop: StopReason, stats: SolverStats) -> Solution {
        Solution {
            t,
            y,
            stop,
            events: std::mem::take(&mut self.events),
            stats,
            samples: std::mem::take(&mut self.samples),
            dense: std::mem::take(&mut self.dense),
        }
    }

    /// Records the dense step of `step` when dense output is asked for.
    fn push_dense(&mut self, step: Accepted, w: &Work) {
        if self.record.dense() {
            self.dense.push(step.t, step.h, &w.dense);
        }
    }

    /// The events whose functions change sign over `step` (from `(t, w.y)` to `(t_new,
    /// w.y_new)`, `w.k[fsal]` its end slope), each located on the step's interpolant (built
    /// only when one crossed), earliest first; `w.g_new` holds the events at `t_new`. Nothing
    /// is recorded.
    fn located_crossings<S: OdeSystem + ?Sized>(
        &self,
        system: &mut S,
        w: &mut Work,
        step: Accepted,
    ) -> Vec<(usize, f64)> {
        let n_events = w.g_old.len();
        if n_events == 0 {
            return Vec::new();
        }
        system.events(step.t_new, &w.y_new, &mut w.g_new);
        let crossing = |i: usize, w: &Work, system: &S| {
            crosses(system.event_direction(i), w.g_old[i], w.g_new[i])
        };
        if !(0..n_events).any(|i| crossing(i, w, system)) {
            return Vec::new();
        }
        (self.fill_dense)(w, step.h);
        let mut hits: Vec<(usize, f64)> = Vec::new();
        for i in 0..n_events {
            if crossing(i, w, system) {
                hits.push((i, locate_event(system, i, step.t, step.h, w)));
            }
        }
        hits.sort_by(|a, b| a.1.total_cmp(&b.1));
        hits
    }

    /// The bookkeeping of the accepted `step` from `(t, w.y)` to `(t_new, w.y_new)`: events
    /// are detected at `t_new` and located on the interpolant (built only when an event
    /// crossed or dense output is recorded), the step is recorded, the state advanced,
    /// [`OdeSystem::after_step`] called, `w.k[0]` set to `f(t_new, y)` (copied from
    /// `w.k[fsal]` unless the state was changed) and the events re-evaluated at the new state.
    ///
    /// Returns the solution when the solve ends with this step (a terminal event, or the last
    /// step); otherwise `w.y` is the state at `t_new`.
    fn accept<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        w: &mut Work,
        step: Accepted,
        stats: &mut SolverStats,
    ) -> Option<Solution> {
        let hits = self.located_crossings(system, w, step);
        self.accept_located(system, w, step, stats, hits)
    }

    /// [`Trace::accept`] with the step's events already found and located
    /// ([`Trace::located_crossings`]).
    fn accept_located<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        w: &mut Work,
        step: Accepted,
        stats: &mut SolverStats,
        hits: Vec<(usize, f64)>,
    ) -> Option<Solution> {
        let Accepted { t, h, t_new, last } = step;
        let n = w.n;
        let n_events = w.g_old.len();
        // The interpolant is built already when an event crossed.
        if hits.is_empty() && self.record.dense() {
            (self.fill_dense)(w, h);
        }

        // The events on the continuous solution of this step, up to a terminal one.
        let mut terminal: Option<(usize, f64, Vec<f64>)> = None;
        for (index, te) in hits {
            let mut ye = vec![0.0; n];
            evaluate_dense(&w.dense, n, (te - t) / h, &mut ye);
            if system.event_terminal(index) {
                terminal = Some((index, te, ye.clone()));
            }
            self.events.push(EventHit {
                index,
                t: te,
                y: ye,
            });
            if terminal.is_some() {
                break;
            }
        }

        if let Some((index, te, ye)) = terminal {
            self.push_dense(step, w);
            if self.record.samples() {
                self.samples.push((te, ye.clone()));
            }
            return Some(self.finish(te, ye, StopReason::Event { index }, *stats));
        }

        self.push_dense(step, w);
        std::mem::swap(&mut w.y, &mut w.y_new);
        // First same as last: the stage is the derivative at the new point, unless the state
        // is changed.
        if system.after_step(t_new, &mut w.y) {
            system.rhs(t_new, &w.y, &mut w.k[0]);
            stats.rhs_evaluations += 1;
        } else {
            let (first, rest) = w.k.split_at_mut(1);
            first[0].copy_from_slice(&rest[self.fsal - 1]);
        }
        if n_events > 0 {
            system.events(t_new, &w.y, &mut w.g_old);
        }
        if self.record.samples() {
            self.samples.push((t_new, w.y.clone()));
        }
        if last {
            return Some(self.finish(t_new, w.y.clone(), StopReason::EndTime, *stats));
        }
        None
    }
}

/// Integrates `system` from `(t0, y0)` towards `t_end` (> `t0`).
///
/// Stops at `t_end` or at the first terminal event, whichever comes first. Events are located
/// on the continuous solution by the Illinois variant of regula falsi, to a time resolution of
/// a few ulps of `t`.
pub fn integrate<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
) -> Result<Solution, SolverError> {
    let n = system.dimension();
    if y0.len() != n {
        return Err(SolverError::InvalidRequest(format!(
            "initial state has {} entries, the system has {n}",
            y0.len()
        )));
    }
    let atol_ok = options.atol >= 0.0 && options.atol.is_finite();
    if !(options.rtol > 0.0 && options.rtol.is_finite() && atol_ok) {
        return Err(SolverError::InvalidRequest(format!(
            "tolerances rtol = {}, atol = {}: rtol must be > 0 and atol >= 0",
            options.rtol, options.atol
        )));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(SolverError::InvalidRequest(format!(
            "time span [{t0}, {t_end}]: must be finite with t_end > t0"
        )));
    }
    if !all_finite(y0) {
        return Err(SolverError::NonFinite {
            t: t0,
            y: y0.to_vec(),
        });
    }
    match options.method {
        Method::Sdirk4 => return sdirk::integrate(system, t0, y0, t_end, options),
        Method::Ros34pw2 => {
            let tableau = rosenbrock::Transformed::ros34pw2();
            return rosenbrock::integrate(system, t0, y0, t_end, options, &tableau);
        }
        Method::ExpRk4 => return exprk::integrate(system, t0, y0, t_end, options),
        Method::DormandPrince45 => {}
    }
    // FSAL: the last stage k[6] is f at the new point.
    let Start {
        mut w,
        mut stats,
        mut trace,
        span,
        h,
    } = start(system, t0, y0, t_end, options, Work::fill_dense, 6, false)?;
    let mut t = t0;
    let mut c = StepControl {
        h,
        last_rejected: false,
        exponent: 0.2,
        growth: 10.0,
    };
    let mut attempts = 0usize;

    loop {
        let last_step = guard_step(&mut attempts, t, &mut c.h, t_end, span, options, &w.y)?;
        let h = c.h;
        let error = step(system, t, h, &mut w, options, &mut stats);
        if !c.judge(error, &mut stats, t, span, &w.y)? {
            continue;
        }
        let t_new = if last_step { t_end } else { t + h };
        let step = Accepted {
            t,
            h,
            t_new,
            last: last_step,
        };
        if let Some(solution) = trace.accept(system, &mut w, step, &mut stats) {
            return Ok(solution);
        }
        t = t_new;
        c.accepted(error, options.max_step_s);
    }
}

/// One Dormand-Prince step from `(t, w.y)` with `w.k[0] = f(t, y)`; fills `w.y_new`, the
/// stages, and returns the scaled RMS error estimate.
fn step<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    h: f64,
    w: &mut Work,
    options: &SolverOptions,
    stats: &mut SolverStats,
) -> f64 {
    let n = w.n;
    let y = &w.y[..n];
    let ys = &mut w.y_stage[..n];
    let [k0, k1, k2, k3, k4, k5, k6] = &mut w.k;
    let (k0, k1, k2, k3, k4, k5, k6) = (
        &mut k0[..n],
        &mut k1[..n],
        &mut k2[..n],
        &mut k3[..n],
        &mut k4[..n],
        &mut k5[..n],
        &mut k6[..n],
    );
    for i in 0..n {
        ys[i] = y[i] + h * (A21 * k0[i]);
    }
    system.rhs(t + C2 * h, ys, k1);
    for i in 0..n {
        ys[i] = y[i] + h * (A31 * k0[i] + A32 * k1[i]);
    }
    system.rhs(t + C3 * h, ys, k2);
    for i in 0..n {
        ys[i] = y[i] + h * (A41 * k0[i] + A42 * k1[i] + A43 * k2[i]);
    }
    system.rhs(t + C4 * h, ys, k3);
    for i in 0..n {
        ys[i] = y[i] + h * (A51 * k0[i] + A52 * k1[i] + A53 * k2[i] + A54 * k3[i]);
    }
    system.rhs(t + C5 * h, ys, k4);
    for i in 0..n {
        ys[i] = y[i] + h * (A61 * k0[i] + A62 * k1[i] + A63 * k2[i] + A64 * k3[i] + A65 * k4[i]);
    }
    system.rhs(t + h, ys, k5);
    let y_new = &mut w.y_new[..n];
    for i in 0..n {
        y_new[i] = y[i] + h * (A71 * k0[i] + A73 * k2[i] + A74 * k3[i] + A75 * k4[i] + A76 * k5[i]);
    }
    system.rhs(t + h, y_new, k6);
    stats.rhs_evaluations += 6;
    let mut sum = 0.0;
    for i in 0..n {
        let e = h * (E1 * k0[i] + E3 * k2[i] + E4 * k3[i] + E5 * k4[i] + E6 * k5[i] + E7 * k6[i]);
        let r = scaled(e, y[i], y_new[i], options);
        sum += r * r;
    }
    if !all_finite(&w.y_new) || !all_finite(&w.k[6]) {
        return f64::NAN;
    }
    (sum / n.max(1) as f64).sqrt()
}

/// The start shared by the steppers: `f` at `(t, y)` into `k[0]` (non-finite is an error),
/// the events' initial values, and the first step size (`options.initial_step_s` or the
/// Hairer-Wanner heuristic), capped by the largest step and the span. With `state_last`
/// (the steppers whose systems prepare a Jacobian at the step's start: Rosenbrock-W,
/// exponential) `f(t, y)` is evaluated again after the heuristic's trial evaluations, so
/// that the system's state is that of the step's start.
fn begin<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    span: f64,
    options: &SolverOptions,
    w: &mut Work,
    stats: &mut SolverStats,
    state_last: bool,
) -> Result<f64, SolverError> {
    system.rhs(t, &w.y, &mut w.k[0]);
    stats.rhs_evaluations += 1;
    if !all_finite(&w.k[0]) {
        return Err(SolverError::NonFinite { t, y: w.y.clone() });
    }
    if system.event_count() > 0 {
        system.events(t, &w.y, &mut w.g_old);
    }
    let h = match options.initial_step_s {
        Some(h) if h > 0.0 => h,
        _ => {
            let h = initial_step(system, t, options, w, stats);
            if state_last {
                system.rhs(t, &w.y, &mut w.k[0]);
                stats.rhs_evaluations += 1;
            }
            h
        }
    };
    Ok(h.min(options.max_step_s).min(span))
}

/// What every stepper starts from ([`start`]).
struct Start {
    /// Work storage holding `y0`, `f(t0, y0)` in `k[0]` and the events' values.
    w: Work,
    stats: SolverStats,
    /// The trace, its first sample at `t0`.
    trace: Trace,
    /// `t_end - t0`.
    span: f64,
    /// The first step size.
    h: f64,
}

/// The start shared by the steppers: work storage and statistics, the trace with the
/// stepper's dense-output filler and the index of its end slope in `k` (`fsal`), then
/// [`begin`] (with `state_last` as there).
#[allow(clippy::too_many_arguments)]
fn start<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    options: &SolverOptions,
    fill_dense: fn(&mut Work, f64),
    fsal: usize,
    state_last: bool,
) -> Result<Start, SolverError> {
    let mut w = Work::new(system.dimension(), system.event_count());
    w.y.copy_from_slice(y0);
    let mut stats = SolverStats::default();
    let trace = Trace::new(options.record, fill_dense, fsal, t0, &w.y);
    let span = t_end - t0;
    let h = begin(system, t0, span, options, &mut w, &mut stats, state_last)?;
    Ok(Start {
        w,
        stats,
        trace,
        span,
        h,
    })
}

/// The step-size control shared by the embedded-pair steppers (Dormand-Prince, Rosenbrock-W,
/// exponential): the step `h`, whether the last attempt was rejected, the error exponent
/// (1 / (embedded order + 1)) and the largest growth per step.
struct StepControl {
    h: f64,
    last_rejected: bool,
    exponent: f64,
    growth: f64,
}

impl StepControl {
    /// After an attempt with scaled error `error` (NaN if the trial was not finite): `Ok(true)`
    /// accepts; otherwise `h` shrinks (by 10 after a non-finite trial, which fails at
    /// rounding level, else by `0.9 error^-exponent` within `[0.2, 1]`) and the attempt
    /// counts as rejected.
    fn judge(
        &mut self,
        error: f64,
        stats: &mut SolverStats,
        t: f64,
        span: f64,
        y: &[f64],
    ) -> Result<bool, SolverError> {
        if !error.is_finite() {
            stats.rejected_steps += 1;
            self.h *= 0.1;
            self.last_rejected = true;
            if self.h < 16.0 * f64::EPSILON * t.abs().max(span) {
                return Err(SolverError::NonFinite { t, y: y.to_vec() });
            }
            return Ok(false);
        }
        if error > 1.0 {
            stats.rejected_steps += 1;
            self.h *= (0.9 * error.powf(-self.exponent)).clamp(0.2, 1.0);
            self.last_rejected = true;
            return Ok(false);
        }
        stats.accepted_steps += 1;
        Ok(true)
    }

    /// A rejection for another reason (a singular iteration matrix): halve the step.
    fn halve(&mut self, stats: &mut SolverStats) {
        stats.rejected_steps += 1;
        self.h *= 0.5;
        self.last_rejected = true;
    }

    /// The step after an accepted one: `0.9 error^-exponent` times `h`, within
    /// `[0.2, growth]`, not growing right after a rejection, at most `max_step`.
    fn accepted(&mut self, error: f64, max_step: f64) {
        let mut factor = (0.9 * error.max(1e-10).powf(-self.exponent)).clamp(0.2, self.growth);
        if self.last_rejected {
            factor = factor.min(1.0);
        }
        self.last_rejected = false;
        self.h = (self.h * factor).min(max_step);
    }
}

/// What an accepted step of [`accept_with_end_slope`] led to.
enum AfterStep {
    /// The solve ends here.
    Done(Solution),
    /// The state is at this new time.
    Advanced(f64),
    /// A terminal event lies inside the step: redo it with this step size, which ends just
    /// past the event (the step was not taken).
    RedoTo(f64),
}

/// Where a redone step ends past the terminal event located inside the first attempt, as a
/// fraction of the distance to the event ([`accept_with_end_slope`]): the event then lies at
/// `1 / 1.001` of the redone step, where the cubic Hermite interpolant's error (the factor
/// `theta^2 (1 - theta)^2` of its remainder) is 1.6e-5 of its mid-step value.
const EVENT_REDO_OVERSHOOT: f64 = 1e-3;

/// An accepted step of the steppers whose end slope is evaluated after acceptance
/// (Rosenbrock-W, exponential): `f(t_new, y_new)` into `k[6]`, then [`Trace::accept`].
///
/// With `redo_terminal` a step across which a terminal event's function changes sign is not
/// taken when the event lies well inside it: the step is redone to end just past the event
/// ([`AfterStep::RedoTo`], [`EVENT_REDO_OVERSHOOT`]), so that the final state is interpolated
/// at the end of a step, where the cubic Hermite dense output is accurate, not in its middle,
/// where its error is of the method's order minus one (on the free-body impact that error
/// dominated the launch's ball speed: the largest over 60 spread deliveries 3.0e-3 km/h
/// interpolated, 7.6e-5 with the step redone; docs/impact.md). The exponential method asks
/// for it; the Rosenbrock-W method, a default nowhere, does not (its `W` depends on the step
/// size, so a redo would also refactor it). Returns the solution if the solve ends here, else
/// the new time (with `k[0]` finite) or the step to redo.
#[allow(clippy::too_many_arguments)]
fn accept_with_end_slope<S: OdeSystem + ?Sized>(
    system: &mut S,
    trace: &mut Trace,
    w: &mut Work,
    stats: &mut SolverStats,
    t: f64,
    h: f64,
    t_end: f64,
    last: bool,
    redo_terminal: bool,
) -> Result<AfterStep, SolverError> {
    let t_new = if last { t_end } else { t + h };
    system.rhs(t_new, &w.y_new, &mut w.k[6]);
    stats.rhs_evaluations += 1;
    let step = Accepted { t, h, t_new, last };
    let hits = trace.located_crossings(system, w, step);
    if redo_terminal {
        if let Some(&(_, te)) = hits.iter().find(|(i, _)| system.event_terminal(*i)) {
            let redo = (te - t) * (1.0 + EVENT_REDO_OVERSHOOT);
            if redo < (1.0 - EVENT_REDO_OVERSHOOT) * h && redo > 0.0 {
                stats.accepted_steps -= 1;
                stats.rejected_steps += 1;
                return Ok(AfterStep::RedoTo(redo));
            }
        }
    }
    if let Some(solution) = trace.accept_located(system, w, step, stats, hits) {
        return Ok(AfterStep::Done(solution));
    }
    if !all_finite(&w.k[0]) {
        return Err(SolverError::NonFinite {
            t: t_new,
            y: w.y.clone(),
        });
    }
    Ok(AfterStep::Advanced(t_new))
}

/// The checks before every step attempt, shared by the steppers: counts the attempt, fails
/// past `options.max_steps` or when `h` has shrunk to rounding level at `t`, and clamps the
/// step to end exactly at `t_end`. Returns whether this is the last step.
fn guard_step(
    attempts: &mut usize,
    t: f64,
    h: &mut f64,
    t_end: f64,
    span: f64,
    options: &SolverOptions,
    y: &[f64],
) -> Result<bool, SolverError> {
    *attempts += 1;
    if *attempts > options.max_steps {
        return Err(SolverError::MaxSteps {
            t,
            max_steps: options.max_steps,
            y: y.to_vec(),
        });
    }
    if *h < 16.0 * f64::EPSILON * t.abs().max(span) {
        return Err(SolverError::StepSizeTooSmall {
            t,
            step_s: *h,
            y: y.to_vec(),
        });
    }
    let last_step = t + *h >= t_end - 1e-14 * span;
    if last_step {
        *h = t_end - t;
    }
    Ok(last_step)
}

/// Hairer's initial step heuristic (HNW I, II.4).
fn initial_step<S: OdeSystem + ?Sized>(
    system: &mut S,
    t: f64,
    options: &SolverOptions,
    w: &mut Work,
    stats: &mut SolverStats,
) -> f64 {
    let n = w.n;
    let scale = |y: f64| options.atol + options.rtol * y.abs();
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..n {
        let s = scale(w.y[i]);
        d0 += (w.y[i] / s).powi(2);
        d1 += (w.k[0][i] / s).powi(2);
    }
    let nf = n.max(1) as f64;
    d0 = (d0 / nf).sqrt();
    d1 = (d1 / nf).sqrt();
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    for i in 0..n {
        w.y_stage[i] = w.y[i] + h0 * w.k[0][i];
    }
    system.rhs(t + h0, &w.y_stage, &mut w.k[1]);
    stats.rhs_evaluations += 1;
    let mut d2 = 0.0;
    for i in 0..n {
        d2 += ((w.k[1][i] - w.k[0][i]) / scale(w.y[i])).powi(2);
    }
    d2 = (d2 / nf).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1)
}

/// Locates the zero of event `index` in the step `[t, t + h]` on the dense interpolant.
fn locate_event<S: OdeSystem + ?Sized>(
    system: &mut S,
    index: usize,
    t: f64,
    h: f64,
    w: &mut Work,
) -> f64 {
    let n = w.n;
    let (mut a, mut b) = (0.0_f64, 1.0_f64);
    let (mut ga, mut gb) = (w.g_old[index], w.g_new[index]);
    if ga == 0.0 {
        return t;
    }
    let mut side = 0i32;
    let resolution = 4.0 * f64::EPSILON * (1.0 + t.abs().max((t + h).abs())) / h;
    for _ in 0..200 {
        if (b - a).abs() <= resolution {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        evaluate_dense(&w.dense, n, c, &mut w.y_probe);
        system.events(t + c * h, &w.y_probe, &mut w.g_probe);
        let gc = w.g_probe[index];
        if gc == 0.0 {
            b = c;
            break;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    t + b * h
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::EndTime => write!(f, "end time reached"),
            StopReason::Event { index } => write!(f, "event {index}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Exponential;
    impl OdeSystem for Exponential {
        fn dimension(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[0];
        }
    }

    /// Harmonic oscillator x'' = -x with an event at x = 0 falling.
    struct Oscillator;
    impl OdeSystem for Oscillator {
        fn dimension(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[1];
            dydt[1] = -y[0];
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
            g[0] = y[0];
        }
        fn event_direction(&self, _index: usize) -> EventDirection {
            EventDirection::Falling
        }
    }

    #[test]
    fn exponential_growth_matches_closed_form_to_tolerance() {
        let options = SolverOptions {
            rtol: 1e-11,
            atol: 1e-14,
            ..Default::default()
        };
        let sol = integrate(&mut Exponential, 0.0, &[1.0], 2.0, &options).unwrap();
        let rel = (sol.y[0] - 2f64.exp()).abs() / 2f64.exp();
        assert!(rel < 1e-9, "e^2 relative error {rel:e} >= 1e-9");
        assert_eq!(sol.stop, StopReason::EndTime);
        assert_eq!(sol.t, 2.0);
    }

    #[test]
    fn global_error_shrinks_at_fifth_order_with_fixed_steps() {
        // With a huge tolerance the controller would grow the step; use max_step to fix it.
        let err = |h: f64| {
            let options = SolverOptions {
                rtol: 1.0,
                atol: 1.0,
                initial_step_s: Some(h),
                max_step_s: h,
                ..Default::default()
            };
            let sol = integrate(&mut Oscillator, 0.0, &[0.0, 1.0], 1.0, &options);
            // x(t) = sin t; the falling event at t = pi is beyond t = 1.
            let sol = sol.unwrap();
            (sol.y[0] - 1f64.sin()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        // Order 5: halving h divides the error by about 32.
        assert!(
            (24.0..44.0).contains(&ratio),
            "error ratio on halving the step {ratio}: expected about 2^5 = 32"
        );
    }

    #[test]
    fn falling_event_of_the_oscillator_is_at_pi_to_1e_9() {
        let options = SolverOptions {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        };
        let sol = integrate(&mut Oscillator, 0.0, &[0.0, 1.0], 10.0, &options).unwrap();
        assert_eq!(sol.stop, StopReason::Event { index: 0 });
        assert!(
            (sol.t - std::f64::consts::PI).abs() < 1e-9,
            "event at {} instead of pi",
            sol.t
        );
        assert!(sol.y[0].abs() < 1e-9);
        assert!((sol.y[1] + 1.0).abs() < 1e-9);
    }

    #[test]
    fn dense_output_matches_closed_form_between_steps() {
        let options = SolverOptions {
            rtol: 1e-9,
            atol: 1e-12,
            record: Record::Dense,
            ..Default::default()
        };
        let sol = integrate(&mut Oscillator, 0.0, &[0.0, 1.0], 3.0, &options).unwrap();
        let mut out = [0.0; 2];
        let mut worst: f64 = 0.0;
        for i in 0..=300 {
            let t = i as f64 * 0.01;
            sol.interpolate(t, &mut out).unwrap();
            worst = worst
                .max((out[0] - t.sin()).abs())
                .max((out[1] - t.cos()).abs());
        }
        assert!(worst < 1e-7, "dense output error {worst:e} >= 1e-7");
        assert!(sol.interpolate(3.5, &mut out).is_err());
        assert!(sol.samples.len() == sol.stats.accepted_steps + 1);
        // The interpolant alone: the same continuous solution, no samples.
        let only = integrate(
            &mut Oscillator,
            0.0,
            &[0.0, 1.0],
            3.0,
            &SolverOptions {
                record: Record::Interpolant,
                ..options
            },
        )
        .unwrap();
        assert!(only.samples.is_empty());
        let mut other = [0.0; 2];
        for i in 0..=300 {
            let t = i as f64 * 0.01;
            sol.interpolate(t, &mut out).unwrap();
            only.interpolate(t, &mut other).unwrap();
            assert_eq!(out, other, "t = {t}");
        }
    }

    struct Blowup;
    impl OdeSystem for Blowup {
        fn dimension(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = y[0] * y[0];
        }
    }

    #[test]
    fn finite_time_blowup_is_reported_with_time_and_state() {
        // y' = y^2, y(0) = 1 blows up at t = 1.
        let err = integrate(&mut Blowup, 0.0, &[1.0], 2.0, &SolverOptions::default()).unwrap_err();
        match err {
            SolverError::StepSizeTooSmall { t, .. }
            | SolverError::NonFinite { t, .. }
            | SolverError::MaxSteps { t, .. } => {
                assert!(
                    t > 0.9 && t < 1.0 + 1e-6,
                    "failure reported at t = {t}, blow-up at 1"
                )
            }
            other => panic!("unexpected error {other:?}"),
        }
    }

    #[test]
    fn invalid_requests_are_rejected() {
        let o = SolverOptions::default();
        assert!(integrate(&mut Exponential, 0.0, &[1.0, 2.0], 1.0, &o).is_err());
        assert!(integrate(&mut Exponential, 1.0, &[1.0], 0.0, &o).is_err());
        assert!(integrate(&mut Exponential, 0.0, &[f64::NAN], 1.0, &o).is_err());
        let bad = SolverOptions {
            rtol: -1.0,
            ..Default::default()
        };
        assert!(integrate(&mut Exponential, 0.0, &[1.0], 1.0, &bad).is_err());
    }
}
