//! The [`OdeSystem`] adapter: a multibody model integrated with state `y = (q, v)`.

use nalgebra::{DMatrix, DVector};

use crate::ode::{EventDirection, OdeSystem};

use super::dynamics::{ConstraintResidual, Inputs, Scratch, State};
use super::forces::ForceElement;
use super::model::Multibody;
use super::MultibodyError;

/// The signature of an event function on the multibody state (kinematics may be computed
/// with the scratch).
pub type MultibodyEventFn = dyn Fn(&Multibody, &State, &mut Scratch) -> f64 + Send + Sync;

/// An event: a root function of the state.
pub struct MultibodyEvent {
    /// The root function.
    pub function: Box<MultibodyEventFn>,
    /// Which crossings count.
    pub direction: EventDirection,
    /// Whether it stops the integration.
    pub terminal: bool,
}

/// Drift statistics of an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriftReport {
    /// Largest constraint residual seen after a step, before projection.
    pub max_before_projection: ConstraintResidual,
    /// Largest constraint residual left after projection (equal to the above without
    /// projection).
    pub max_after_projection: ConstraintResidual,
    /// Number of accepted steps the projection changed.
    pub projections: usize,
}

/// A multibody model as an [`OdeSystem`]: `y = (q, v)`, `dy/dt = (q'(q, v), vdot)`.
pub struct MultibodySystem<'m> {
    model: &'m Multibody,
    scratch: Scratch,
    state: State,
    /// Extra force elements for this integration (per worker).
    pub elements: Vec<Box<dyn ForceElement>>,
    /// Project onto the constraint manifolds (and normalise quaternions) after every accepted
    /// step. Default true.
    pub projection: bool,
    /// With `projection`, project only once a residual exceeds this (position [m], velocity
    /// [m/s]); below it the step is left as it is and the residual reported. Default zero:
    /// project after every step.
    pub projection_trigger: ConstraintResidual,
    events: Vec<MultibodyEvent>,
    drift: DriftReport,
    error: Option<MultibodyError>,
    /// The structured `W` of the Rosenbrock-W method for a model with flexible bodies
    /// (`S` = their elastic damping; loop constraints are left out of `W`).
    w: Option<DenseW>,
    /// Right-hand side buffer for `prepare_w`.
    w_dydt: Vec<f64>,
    /// Whether the scratch holds the forward dynamics (mass matrix) of `state`.
    rhs_fresh: bool,
}

/// The velocity block of a Rosenbrock-W method's `W = I - h gamma J` when the stiff part of
/// `dvdot/dv` is `-M^-1 S`: `W_v = M^-1 (M + h gamma S)`, so `x_v = (M + h gamma S)^-1 M b_v`;
/// one LU of the `nv x nv` matrix per `h gamma` (the stages of a step share it). Used with
/// `S = C`, the flexible bodies' elastic damping ([`Multibody::elastic_damping`]), by
/// [`MultibodySystem`], and with `S = C - G^T D G` (plus the contact) by the attached impact.
pub(crate) struct DenseW {
    /// `M`, the mass matrix of the step's first evaluation.
    pub mass: DMatrix<f64>,
    /// `S`.
    pub stiff: DMatrix<f64>,
    lu: DMatrix<f64>,
    pivots: Vec<usize>,
    /// The `h gamma` of `lu` (NaN: not factored).
    h_gamma: f64,
    ok: bool,
    work: Vec<f64>,
}

impl DenseW {
    /// Zero `M` and `S` of size `nv`.
    pub fn new(nv: usize) -> Self {
        Self {
            mass: DMatrix::zeros(nv, nv),
            stiff: DMatrix::zeros(nv, nv),
            lu: DMatrix::zeros(nv, nv),
            pivots: vec![0; nv],
            h_gamma: f64::NAN,
            ok: false,
            work: vec![0.0; nv],
        }
    }

    /// Forgets the factorisation (after `mass` or `stiff` changed).
    pub fn invalidate(&mut self) {
        self.h_gamma = f64::NAN;
    }

    /// `b_v <- (M + h gamma S)^-1 M b_v`; leaves `b_v` as it is if the matrix is singular.
    pub fn solve(&mut self, h_gamma: f64, bv: &mut [f64]) {
        if self.h_gamma != h_gamma {
            let lu = self.lu.as_mut_slice();
            lu.copy_from_slice(self.mass.as_slice());
            for (l, st) in lu.iter_mut().zip(self.stiff.as_slice()) {
                *l += h_gamma * st;
            }
            self.ok = crate::ode::lu::factor(&mut self.lu, &mut self.pivots);
            self.h_gamma = h_gamma;
        }
        if !self.ok {
            return;
        }
        // M b as a sum of M's columns (contiguous in column-major storage).
        self.work.as_mut_slice().fill(0.0);
        for (column, b) in self.mass.as_slice().chunks_exact(bv.len()).zip(bv.iter()) {
            for (x, m) in self.work.iter_mut().zip(column) {
                *x += m * b;
            }
        }
        crate::ode::lu::solve(&self.lu, &self.pivots, &mut self.work);
        bv.copy_from_slice(&self.work);
    }
}

impl<'m> MultibodySystem<'m> {
    /// A system for `model` with projection enabled and no extra elements or events.
    pub fn new(model: &'m Multibody) -> Self {
        Self {
            model,
            scratch: model.scratch(),
            state: model.state(),
            elements: Vec::new(),
            projection: true,
            projection_trigger: ConstraintResidual::default(),
            events: Vec::new(),
            drift: DriftReport::default(),
            error: None,
            w: model.elastic_damping().map(|c| {
                let mut w = DenseW::new(model.nv());
                w.stiff = c;
                w
            }),
            w_dydt: Vec::new(),
            rhs_fresh: false,
        }
    }
    /// Add an event function.
    pub fn add_event(&mut self, event: MultibodyEvent) {
        self.events.push(event);
    }
    /// The model.
    pub fn model(&self) -> &Multibody {
        self.model
    }
    /// The ODE state vector of a multibody state.
    pub fn y_from_state(&self, state: &State) -> Vec<f64> {
        let mut y = Vec::with_capacity(self.model.nq() + self.model.nv());
        y.extend_from_slice(state.q.as_slice());
        y.extend_from_slice(state.v.as_slice());
        y
    }
    /// The multibody state of an ODE state vector.
    pub fn state_from_y(&self, t: f64, y: &[f64]) -> State {
        let nq = self.model.nq();
        State {
            t,
            q: DVector::from_column_slice(&y[..nq]),
            v: DVector::from_column_slice(&y[nq..]),
        }
    }
    /// Drift statistics so far.
    pub fn drift(&self) -> DriftReport {
        self.drift
    }
    /// The first dynamics failure met by the right-hand side (the integrator then reports a
    /// non-finite state at that time).
    pub fn error(&self) -> Option<&MultibodyError> {
        self.error.as_ref()
    }
    /// The scratch of the last evaluation (multipliers, constraint rank, kinematics).
    pub fn scratch(&self) -> &Scratch {
        &self.scratch
    }
    /// The scratch if the last right-hand side was evaluated at exactly `(t, y)` and nothing
    /// has touched it since: it then holds that state's kinematics, and with loop
    /// constraints their residuals and rates. Lets a wrapper's events and post-step checks
    /// at the step's end reuse the last stage instead of recomputing the kinematics.
    pub fn scratch_at(&self, t: f64, y: &[f64]) -> Option<&Scratch> {
        let nq = self.model.nq();
        let same = self.rhs_fresh
            && t == self.state.t
            && y[..nq] == *self.state.q.as_slice()
            && y[nq..] == *self.state.v.as_slice();
        same.then_some(&self.scratch)
    }

    fn load(&mut self, t: f64, y: &[f64]) {
        self.rhs_fresh = false;
        let nq = self.model.nq();
        self.state.t = t;
        self.state.q.as_mut_slice().copy_from_slice(&y[..nq]);
        self.state.v.as_mut_slice().copy_from_slice(&y[nq..]);
    }
}

fn max_residual(a: ConstraintResidual, b: ConstraintResidual) -> ConstraintResidual {
    ConstraintResidual {
        position_m: a.position_m.max(b.position_m),
        velocity_mps: a.velocity_mps.max(b.velocity_mps),
    }
}

impl OdeSystem for MultibodySystem<'_> {
    fn dimension(&self) -> usize {
        self.model.nq() + self.model.nv()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.load(t, y);
        let nq = self.model.nq();
        let inputs = Inputs {
            joint_forces: None,
            elements: &self.elements,
        };
        match self
            .model
            .forward_dynamics(&self.state, &inputs, &mut self.scratch)
        {
            Ok(vdot) => {
                dydt[nq..].copy_from_slice(vdot.as_slice());
                self.model.configuration_rate_at(
                    &self.scratch.kinematics,
                    &y[..nq],
                    &y[nq..],
                    &mut dydt[..nq],
                );
                self.rhs_fresh = true;
            }
            Err(e) => {
                if self.error.is_none() {
                    self.error = Some(e);
                }
                dydt.fill(f64::NAN);
            }
        }
    }

    fn prepare_w(&mut self, t: f64, y: &[f64]) -> bool {
        if self.w.is_none() {
            return false;
        }
        if self.scratch_at(t, y).is_none() {
            let mut dydt = std::mem::take(&mut self.w_dydt);
            dydt.resize(y.len(), 0.0);
            self.rhs(t, y, &mut dydt);
            self.w_dydt = dydt;
        }
        let mass = self.scratch.mass_matrix();
        let w = self.w.as_mut().expect("checked above");
        w.mass.copy_from(mass);
        w.invalidate();
        true
    }

    fn solve_w(&mut self, h_gamma: f64, b: &mut [f64]) {
        let nq = self.model.nq();
        if let Some(w) = self.w.as_mut() {
            w.solve(h_gamma, &mut b[nq..]);
        }
    }

    fn event_count(&self) -> usize {
        self.events.len()
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.load(t, y);
        for (k, e) in self.events.iter().enumerate() {
            g[k] = (e.function)(self.model, &self.state, &mut self.scratch);
        }
    }

    fn event_direction(&self, index: usize) -> EventDirection {
        self.events[index].direction
    }

    fn event_terminal(&self, index: usize) -> bool {
        self.events[index].terminal
    }

    fn after_step(&mut self, t: f64, y: &mut [f64]) -> bool {
        // The residuals at (t, y): from the last stage's evaluation when it was at this state
        // (an explicit method's last stage, first same as last), else recomputed.
        let fresh = self.scratch_at(t, y).is_some();
        let residual = |sys: &mut Self| {
            if fresh {
                sys.scratch.last_constraint_residual()
            } else {
                sys.model.constraint_residual(&sys.state, &mut sys.scratch)
            }
        };
        if !fresh {
            self.load(t, y);
        }
        if !self.projection {
            if !self.model.constraints().is_empty() {
                let r = residual(self);
                self.drift.max_before_projection =
                    max_residual(self.drift.max_before_projection, r);
                self.drift.max_after_projection = self.drift.max_before_projection;
            }
            return false;
        }
        if self.projection_trigger.position_m > 0.0 || self.projection_trigger.velocity_mps > 0.0 {
            let r = residual(self);
            if r.position_m <= self.projection_trigger.position_m
                && r.velocity_mps <= self.projection_trigger.velocity_mps
            {
                self.drift.max_before_projection =
                    max_residual(self.drift.max_before_projection, r);
                self.drift.max_after_projection = max_residual(self.drift.max_after_projection, r);
                return false;
            }
        }
        // The projection changes the state and the scratch.
        self.rhs_fresh = false;
        match self.model.project(&mut self.state, &mut self.scratch) {
            Ok(report) => {
                self.drift.max_before_projection =
                    max_residual(self.drift.max_before_projection, report.before);
                self.drift.max_after_projection =
                    max_residual(self.drift.max_after_projection, report.after);
                if report.changed {
                    self.drift.projections += 1;
                    let nq = self.model.nq();
                    y[..nq].copy_from_slice(self.state.q.as_slice());
                    y[nq..].copy_from_slice(self.state.v.as_slice());
                }
                report.changed
            }
            Err(e) => {
                if self.error.is_none() {
                    self.error = Some(e);
                }
                y.fill(f64::NAN);
                true
            }
        }
    }
}
