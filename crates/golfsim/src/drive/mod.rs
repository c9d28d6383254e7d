//! The complete forward-dynamic drive (06-drive-and-optimization.md): the golfer swings the
//! club from the address, the ball is placed where the swing strikes it best, the impact
//! launches it and it flies.
//!
//! Pipeline of [`DriveModel::evaluate`]:
//! 1. the golfer model for the swing's `h_p` and its address ([`crate::golfer`]);
//! 2. the swing from the address at rest until the head has passed the tee band
//!    ([`swing::run_swing`], dense output);
//! 3. **ball placement**: the candidate strike instants are those after the top of the
//!    backswing where the ball, touching the face at CF, would sit with its lowest point
//!    between the ground and the highest tee (`longest_tee_m - tee_depth_m`), the face moves
//!    towards it, the head has not touched the ground since the top, the ball is not too
//!    close to the body and the face is not too open or closed. The feasible instants form
//!    intervals (their ends located by bisection on the continuous solution); each is
//!    sampled uniformly, the best sample's bracket is refined by Brent's search
//!    (parabolic steps safeguarded by golden sections);
//! 4. at each candidate a strike ([`strike::Striker`]) and the flight; the largest carry
//!    fixes the ball position and the outcome;
//! 5. a swing without a feasible instant is discarded with a typed reason ([`DiscardReason`])
//!    and a graded distance from feasibility ([`Discard::distance_from_feasible`]).
//!
//! The compiled [`DriveModel`] is immutable and `Sync`: share one between threads; each call
//! allocates its own scratch. Identical input gives bit-identical output.

// Monogram notation (style.md: `p_WH`, `R_WC`) needs upper-case frame letters in names.
#![allow(non_snake_case)]

pub mod output;
pub mod params;
pub mod strike;
pub mod swing;

use std::time::{Duration, Instant};

use nalgebra::Vector3;

use crate::ball::BallParams;
use crate::club::assembly::{static_equilibrium, ShaftModel};
use crate::club::ClubParams;
use crate::error::{ValidationError, Validator};
use crate::flight::{FlightModel, FlightOutcome};
use crate::golfer::address::AddressPose;
use crate::golfer::model::GolferModel;
use crate::golfer::swing::{Swing, SwingStop, SwingSummary};
use crate::golfer::{GolferParams, GolferTorques, SwingTimings};
use crate::impact::full_club::FullClubShaft;
use crate::impact::{Delivery, FreeBodyImpact, ImpactOutcome, ImpactParams, ImpactRecording};
use crate::multibody::{Scratch, State};
use crate::params::Scenario;
use crate::search::brent_maximise;

pub use params::{DriveParams, SwingParams, LONGEST_LEGAL_TEE_M};
pub use strike::StrikeModel;
use strike::{AttachedStrike, FreeBodyStrike, Striker};
use swing::{ball_at_face, run_swing, DriveSwing, SwingEnd, SwingSettings};

/// Why a swing was discarded (06-drive-and-optimization.md step 5).
#[derive(Clone, Debug, PartialEq)]
pub enum DiscardReason {
    /// The swing could not be simulated (the solver's or the address's message).
    SimulationFailed {
        /// What failed.
        message: String,
    },
    /// The club never turned back and through: no top of the backswing, or no strike before
    /// the time limit.
    NoDownswing {
        /// Where the swing stopped [s].
        stopped_s: f64,
    },
    /// The clubhead never comes low enough for the tee: the ball touching the face at CF would
    /// sit with its lowest point above the highest tee at every instant of the downswing.
    HeadTooHigh {
        /// The lowest ball-bottom height reached after the top [m].
        lowest_ball_bottom_m: f64,
        /// The highest tee [m].
        max_tee_height_m: f64,
    },
    /// The head touches the ground (lowest sole point below it), from the top of the
    /// backswing on, before any instant at which it could strike a teed ball.
    GroundContact {
        /// When the sole first reaches the ground [s].
        time_s: f64,
        /// How deep the sole goes below the ground before the tee band [m] (at least 0).
        depth_m: f64,
    },
    /// At every instant the head could strike, the ball would sit too close to the body.
    TooCloseToBody {
        /// The largest distance in front of the pelvis axis at those instants [m].
        best_distance_m: f64,
        /// The threshold [m].
        min_distance_m: f64,
    },
    /// At every remaining instant the face is too open or closed.
    FaceTooOpenOrClosed {
        /// The smallest face angle magnitude at those instants [deg].
        best_face_angle_deg: f64,
        /// The threshold [deg].
        max_face_angle_deg: f64,
    },
    /// Every candidate strike failed (impact or flight error).
    NoValidStrike {
        /// The first failure's message.
        message: String,
    },
    /// With `drive.max_shaft_deflection_fraction` set and a flexible shaft: before the best
    /// strike the shaft's lead or droop exceeded that fraction of its flexible length (the
    /// beam model's moderate-deflection range).
    ShaftOverDeflected {
        /// The largest |lead| or |droop| over the flexible length before the strike.
        peak_fraction: f64,
        /// When it happened [s].
        time_s: f64,
        /// The limit.
        max_fraction: f64,
    },
}

/// A discarded swing: the reason and how far it is from feasible.
#[derive(Clone, Debug, PartialEq)]
pub struct Discard {
    /// Why.
    pub reason: DiscardReason,
    /// Top of the backswing, if reached [s].
    pub top_of_backswing_time_s: Option<f64>,
    /// Largest torso-loop drift over the swing [m].
    pub max_constraint_drift_m: f64,
}

/// `x / (1 + x)` for `x >= 0`: maps a violation into `[0, 1)`.
fn squash(x: f64) -> f64 {
    let x = x.max(0.0);
    if x.is_finite() {
        x / (1.0 + x)
    } else {
        1.0
    }
}

impl Discard {
    /// A graded distance from feasibility, `> 0` (a feasible swing has 0). Lexicographic by
    /// how far the pipeline got, then by the size of the violation:
    /// simulation failed 6; no downswing 5; head too high `4 + s(excess / 0.1 m)`; ground
    /// contact `3 + s(depth / 0.1 m)`; too close `2 + s(shortfall / 0.1 m)`; face
    /// `1 + s(excess / 10 deg)`; no valid strike 0.5; shaft over-deflected (found after the
    /// strike) `0.25 (1 + s(excess / 0.1))`, the excess in fractions of the flexible length;
    /// with `s(x) = x / (1 + x)`. An optimiser
    /// maximising carry can score a discarded swing as `-(scale * distance)`, worse than any
    /// feasible one.
    pub fn distance_from_feasible(&self) -> f64 {
        match &self.reason {
            DiscardReason::SimulationFailed { .. } => 6.0,
            DiscardReason::NoDownswing { .. } => 5.0,
            DiscardReason::HeadTooHigh {
                lowest_ball_bottom_m,
                max_tee_height_m,
            } => 4.0 + squash((lowest_ball_bottom_m - max_tee_height_m) / 0.1),
            DiscardReason::GroundContact { depth_m, .. } => 3.0 + squash(depth_m / 0.1),
            DiscardReason::TooCloseToBody {
                best_distance_m,
                min_distance_m,
            } => 2.0 + squash((min_distance_m - best_distance_m) / 0.1),
            DiscardReason::FaceTooOpenOrClosed {
                best_face_angle_deg,
                max_face_angle_deg,
            } => 1.0 + squash((best_face_angle_deg - max_face_angle_deg) / 10.0),
            DiscardReason::NoValidStrike { .. } => 0.5,
            DiscardReason::ShaftOverDeflected {
                peak_fraction,
                max_fraction,
                ..
            } => 0.25 * (1.0 + squash((peak_fraction - max_fraction) / 0.1)),
        }
    }

    /// Short machine name of the reason (`head_too_high`, ...).
    pub fn code(&self) -> &'static str {
        match self.reason {
            DiscardReason::SimulationFailed { .. } => "simulation_failed",
            DiscardReason::NoDownswing { .. } => "no_downswing",
            DiscardReason::HeadTooHigh { .. } => "head_too_high",
            DiscardReason::GroundContact { .. } => "ground_contact",
            DiscardReason::TooCloseToBody { .. } => "too_close_to_body",
            DiscardReason::FaceTooOpenOrClosed { .. } => "face_too_open_or_closed",
            DiscardReason::NoValidStrike { .. } => "no_valid_strike",
            DiscardReason::ShaftOverDeflected { .. } => "shaft_over_deflected",
        }
    }
}

impl std::fmt::Display for Discard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.reason {
            DiscardReason::SimulationFailed { message } => {
                write!(f, "the swing could not be simulated: {message}")
            }
            DiscardReason::NoDownswing { stopped_s } => write!(
                f,
                "no downswing strike: the club never turned back and through before {stopped_s:.3} s"
            ),
            DiscardReason::HeadTooHigh {
                lowest_ball_bottom_m,
                max_tee_height_m,
            } => write!(
                f,
                "the clubhead never comes low enough for the tee: a ball at CF would sit at least {:.1} mm up, the highest tee is {:.1} mm",
                lowest_ball_bottom_m * 1e3,
                max_tee_height_m * 1e3
            ),
            DiscardReason::GroundContact { time_s, depth_m } => write!(
                f,
                "the head touches the ground at {time_s:.4} s (sole {:.1} mm deep) before it can strike a teed ball",
                depth_m * 1e3
            ),
            DiscardReason::TooCloseToBody {
                best_distance_m,
                min_distance_m,
            } => write!(
                f,
                "the ball would sit too close to the body: at most {best_distance_m:.3} m in front of the pelvis axis, at least {min_distance_m:.3} m needed"
            ),
            DiscardReason::FaceTooOpenOrClosed {
                best_face_angle_deg,
                max_face_angle_deg,
            } => write!(
                f,
                "the face is too open or closed at every possible strike: at best {best_face_angle_deg:.1} deg, at most {max_face_angle_deg:.1} deg allowed"
            ),
            DiscardReason::NoValidStrike { message } => {
                write!(f, "every candidate strike failed: {message}")
            }
            DiscardReason::ShaftOverDeflected {
                peak_fraction,
                time_s,
                max_fraction,
            } => write!(
                f,
                "the shaft deflects {:.0} % of its flexible length at {time_s:.3} s before the strike, beyond the {:.0} % allowed (drive.max_shaft_deflection_fraction)",
                100.0 * peak_fraction,
                100.0 * max_fraction
            ),
        }
    }
}

/// One evaluated candidate instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CandidateCarry {
    /// Strike instant [s].
    pub t_s: f64,
    /// Carry [m] (NaN if the strike or the flight failed).
    pub carry_m: f64,
}

/// The outcome of a complete drive.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveOutcome {
    /// The swing's timings.
    pub timings: SwingTimings,
    /// Strike instant (first contact) [s].
    pub impact_time_s: f64,
    /// Top of the backswing [s].
    pub top_of_backswing_time_s: f64,
    /// `t_top / (t_impact - t_top)`.
    pub tempo: f64,
    /// The clubhead delivery at first contact.
    pub delivery: Delivery,
    /// The impact.
    pub impact: ImpactOutcome,
    /// The flight.
    pub flight: FlightOutcome,
    /// The ball's centre at rest before the strike [m, world].
    pub ball_position_m: Vector3<f64>,
    /// The ball's lowest point above the ground [m].
    pub tee_height_m: f64,
    /// Largest torso-loop drift over the swing (before projection) [m].
    pub max_constraint_drift_m: f64,
    /// The feasible strike intervals [s].
    pub feasible_intervals: Vec<(f64, f64)>,
    /// Every candidate evaluated, in evaluation order.
    pub candidates: Vec<CandidateCarry>,
}

/// Wall-clock time per phase of one evaluation (not part of the outcome: not reproducible).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Golfer model for `h_p` and the address.
    pub setup: Duration,
    /// The swing integration.
    pub swing: Duration,
    /// Locating the feasible strike intervals.
    pub placement: Duration,
    /// The impacts.
    pub impacts: Duration,
    /// The flights.
    pub flights: Duration,
}

/// An error building the drive model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriveError {
    /// Invalid parameters.
    #[error(transparent)]
    Invalid(#[from] ValidationError),
    /// A sub-model could not be built.
    #[error("{0}")]
    Build(String),
}

/// The compiled drive: immutable, `Sync`; evaluate any number of swings with it.
pub struct DriveModel {
    ball: BallParams,
    impact: ImpactParams,
    golfer: GolferParams,
    club: ClubParams,
    params: DriveParams,
    free_body: FreeBodyStrike,
    flight: FlightModel,
    ball_radius_m: f64,
    timings: SwingTimings,
}

/// Everything [`DriveModel::evaluate`] computes on the way, for reports and figures.
pub struct DriveRun {
    /// The golfer model of this `h_p`.
    pub golfer: GolferModel,
    /// Its compiled torques.
    pub torques: GolferTorques,
    /// The address.
    pub address: AddressPose,
    /// The swing.
    pub swing: DriveSwing,
    /// The outcome or the discard.
    pub result: Result<DriveOutcome, Discard>,
}

/// What the placement measures at one instant.
#[derive(Clone, Copy, Debug)]
struct Probe {
    ball_bottom_m: f64,
    sole_m: f64,
    distance_m: f64,
    face_rad: f64,
    approach_mps: f64,
}

/// Which constraints a margin includes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Band,
    Distance,
    Face,
}

struct Work<'a> {
    golfer: &'a GolferModel,
    swing: &'a DriveSwing,
    state: State,
    scratch: Scratch,
    y: Vec<f64>,
}

impl Work<'_> {
    fn load(&mut self, t: f64) {
        self.swing
            .state_at(self.golfer, t, &mut self.state, &mut self.y);
        self.golfer
            .multibody
            .kinematics(&self.state, &mut self.scratch);
    }
}

impl DriveModel {
    /// Validates and compiles the scenario's golfer, club, ball, impact, flight and drive
    /// sections.
    pub fn new(scenario: &Scenario) -> Result<Self, DriveError> {
        scenario.validate()?;
        let impact = FreeBodyImpact::new(
            &scenario.club.head,
            &scenario.ball,
            &scenario.impact,
            scenario.environment.gravity_mps2,
        )
        .map_err(|e| DriveError::Build(e.to_string()))?;
        let ball_radius_m = impact.ball().radius_m;
        let flight = FlightModel::new(&scenario.environment, &scenario.ball, &scenario.flight)
            .map_err(|e| DriveError::Build(e.to_string()))?;
        Ok(Self {
            ball: scenario.ball.clone(),
            impact: scenario.impact.clone(),
            golfer: scenario.golfer.clone(),
            club: scenario.club.clone(),
            params: scenario.drive.clone(),
            free_body: FreeBodyStrike { impact },
            flight,
            ball_radius_m,
            timings: scenario.swing.timings.unwrap_or_default(),
        })
    }

    /// The scenario's swing (its `swing.timings`, or the reference timings).
    pub fn timings(&self) -> SwingTimings {
        self.timings
    }

    /// The drive section.
    pub fn params(&self) -> &DriveParams {
        &self.params
    }

    /// How strikes are computed (for reports).
    pub fn striker_description(&self) -> &'static str {
        match self.params.strike {
            StrikeModel::Attached => {
                "full-club impact with the golfer attached (golfer torques acting)"
            }
            StrikeModel::FreeBody => self.free_body.describe(),
        }
    }

    /// The striker of one evaluation.
    fn striker<'a>(
        &'a self,
        golfer: &GolferModel,
        torques: &GolferTorques,
    ) -> Result<Box<dyn Striker + 'a>, String> {
        Ok(match self.params.strike {
            StrikeModel::Attached => Box::new(
                AttachedStrike::new(golfer, torques, &self.ball, &self.impact)
                    .map_err(|e| e.to_string())?,
            ),
            StrikeModel::FreeBody => Box::new(&self.free_body),
        })
    }

    /// One complete drive with `timings`.
    pub fn evaluate(&self, timings: &SwingTimings) -> Result<DriveOutcome, Discard> {
        self.evaluate_profiled(timings).0
    }

    /// [`DriveModel::evaluate`] with the wall-clock time of each phase.
    pub fn evaluate_profiled(
        &self,
        timings: &SwingTimings,
    ) -> (Result<DriveOutcome, Discard>, PhaseTimes) {
        let mut times = PhaseTimes::default();
        let result = match self.run(timings, &mut times) {
            Ok(run) => run.result,
            Err(d) => Err(d),
        };
        (result, times)
    }

    fn failed(message: String) -> Discard {
        Discard {
            reason: DiscardReason::SimulationFailed { message },
            top_of_backswing_time_s: None,
            max_constraint_drift_m: 0.0,
        }
    }

    /// Runs the whole pipeline and keeps the golfer model and the swing (for reports and
    /// figures). `Err` only where no swing could be simulated.
    pub fn run(&self, timings: &SwingTimings, times: &mut PhaseTimes) -> Result<DriveRun, Discard> {
        let clock = Instant::now();
        let torques =
            GolferTorques::new(&self.golfer, timings).map_err(|e| Self::failed(e.to_string()))?;
        let shaft = match self.params.shaft {
            FullClubShaft::Rigid => None,
            FullClubShaft::Ritz => Some(ShaftModel::ritz(self.club.shaft.coordinates)),
            FullClubShaft::Chain => Some(ShaftModel::chain(self.params.chain_segments)),
        };
        let golfer = GolferModel::with_shaft(&self.golfer, &self.club, timings.h_p, shaft)
            .map_err(|e| Self::failed(e.to_string()))?;
        let mut address = golfer
            .solve_address()
            .map_err(|e| Self::failed(e.to_string()))?;
        if !golfer.elastic.is_empty() {
            // The shaft in static equilibrium under gravity, the golfer held at the address.
            let held = State {
                t: 0.0,
                q: address.q.clone(),
                v: nalgebra::DVector::zeros(golfer.multibody.nv()),
            };
            let eq = static_equilibrium(&golfer.multibody, &held, &golfer.elastic, &[])
                .map_err(|e| Self::failed(e.to_string()))?;
            address.q = eq.state.q;
        }
        times.setup = clock.elapsed();
        let clock = Instant::now();
        let p = &self.params;
        let settings = SwingSettings {
            rtol: p.swing_rtol,
            atol: p.swing_atol,
            max_step_s: p.swing_max_step_s,
            time_limit_s: p.swing_time_limit_s,
            ball_radius_m: self.ball_radius_m,
            max_tee_m: p.max_tee_height_m(),
            method: p.swing_method.resolve(golfer.stiffest_elastic_rate_per_s),
            projection_trigger: crate::multibody::ConstraintResidual {
                position_m: p.swing_projection_trigger_m,
                velocity_mps: p.swing_projection_trigger_mps,
            },
        };
        let swing = run_swing(&golfer, &torques, &address, &settings)
            .map_err(|e| Self::failed(e.to_string()))?;
        times.swing = clock.elapsed();
        let result = match self.striker(&golfer, &torques) {
            Ok(striker) => self.place_and_strike(&golfer, &swing, striker.as_ref(), timings, times),
            Err(message) => Err(Discard {
                reason: DiscardReason::SimulationFailed { message },
                top_of_backswing_time_s: swing.top_s,
                max_constraint_drift_m: swing.drift.max_before_projection.position_m,
            }),
        };
        Ok(DriveRun {
            golfer,
            torques,
            address,
            swing,
            result,
        })
    }

    fn probe(&self, w: &mut Work, t: f64) -> Probe {
        w.load(t);
        let g = w.golfer;
        let c = g.club_kinematics_from(&w.scratch);
        let ball = ball_at_face(g, &c, self.ball_radius_m);
        let n = c.R_WH * (g.head.R_HC * Vector3::x());
        let h = &g.club_handle;
        let v_cf = w
            .scratch
            .kinematics
            .point_velocity(Some(h.head_body), &h.points.face_centre);
        Probe {
            ball_bottom_m: ball.bottom_m,
            sole_m: c.lowest_sole_W.z,
            distance_m: g.geometry.hip_W.y - ball.centre_W.y,
            face_rad: c.face_angle_rad(&g.head),
            approach_mps: v_cf.dot(&n),
        }
    }

    /// The smallest of the constraint margins of `level` (>= 0 where feasible).
    fn margin(&self, p: &Probe, level: Level) -> f64 {
        let h = self.params.max_tee_height_m();
        let mut m = p
            .ball_bottom_m
            .min(h - p.ball_bottom_m)
            .min(p.approach_mps * 1e-3);
        if level >= Level::Distance {
            m = m.min(p.distance_m - self.params.min_ball_distance_m);
        }
        if level >= Level::Face {
            m = m.min(0.1 * (self.params.max_face_angle_deg.to_radians() - p.face_rad.abs()));
        }
        m
    }

    /// The grid of the placement: every accepted step in `[a, b]`, each split in four.
    fn grid(swing: &DriveSwing, a: f64, b: f64) -> Vec<f64> {
        let mut steps: Vec<f64> = swing
            .solution
            .samples
            .iter()
            .map(|(t, _)| *t)
            .filter(|t| *t > a && *t < b)
            .collect();
        steps.insert(0, a);
        steps.push(b);
        let mut grid = Vec::with_capacity(4 * steps.len());
        for pair in steps.windows(2) {
            for k in 0..4 {
                grid.push(pair[0] + (pair[1] - pair[0]) * k as f64 / 4.0);
            }
        }
        grid.push(b);
        grid
    }

    /// Bisection for the sign change of `f` in `[lo, hi]` (`f(lo) < 0 <= f(hi)` or the
    /// reverse); returns the end of the bracket on the feasible (>= 0) side.
    fn bisect(mut lo: f64, mut hi: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let flo = f(lo) >= 0.0;
        for _ in 0..60 {
            if hi - lo < 1e-10 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            if (f(mid) >= 0.0) == flo {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        if flo {
            lo
        } else {
            hi
        }
    }

    /// The intervals of the grid's span where the margin of `level` is >= 0 (`probes` are
    /// the grid's measures).
    fn intervals(
        &self,
        w: &mut Work,
        grid: &[f64],
        probes: &[Probe],
        level: Level,
    ) -> Vec<(f64, f64)> {
        let values: Vec<f64> = probes.iter().map(|p| self.margin(p, level)).collect();
        let mut out = Vec::new();
        let mut start: Option<f64> = if values[0] >= 0.0 {
            Some(grid[0])
        } else {
            None
        };
        for i in 1..grid.len() {
            let (was, is) = (values[i - 1] >= 0.0, values[i] >= 0.0);
            if was == is {
                continue;
            }
            let edge = Self::bisect(grid[i - 1], grid[i], |t| {
                let p = self.probe(w, t);
                self.margin(&p, level)
            });
            if is {
                start = Some(edge);
            } else if let Some(s) = start.take() {
                out.push((s, edge));
            }
        }
        if let Some(s) = start {
            out.push((s, grid[grid.len() - 1]));
        }
        out
    }

    /// Sample points of `intervals`: the grid points inside them and their ends.
    fn points_in(grid: &[f64], intervals: &[(f64, f64)]) -> Vec<f64> {
        let mut v = Vec::new();
        for &(a, b) in intervals {
            v.push(a);
            v.extend(grid.iter().filter(|t| **t > a && **t < b));
            v.push(b);
        }
        v
    }

    fn place_and_strike(
        &self,
        golfer: &GolferModel,
        swing: &DriveSwing,
        striker: &dyn Striker,
        timings: &SwingTimings,
        times: &mut PhaseTimes,
    ) -> Result<DriveOutcome, Discard> {
        let clock = Instant::now();
        let drift = swing.drift.max_before_projection.position_m;
        let discard = |reason| Discard {
            reason,
            top_of_backswing_time_s: swing.top_s,
            max_constraint_drift_m: drift,
        };
        let t_end = swing.solution.t;
        let Some(t_top) = swing.top_s else {
            return Err(discard(DiscardReason::NoDownswing { stopped_s: t_end }));
        };
        let mb = &golfer.multibody;
        let mut w = Work {
            golfer,
            swing,
            state: mb.state(),
            scratch: mb.scratch(),
            y: vec![0.0; mb.nq() + mb.nv()],
        };
        let h_max = self.params.max_tee_height_m();
        let grid = Self::grid(swing, t_top, t_end);
        let probes: Vec<Probe> = grid.iter().map(|&t| self.probe(&mut w, t)).collect();
        let lowest_b = probes
            .iter()
            .map(|p| p.ball_bottom_m)
            .fold(f64::INFINITY, f64::min);
        if lowest_b > h_max {
            return Err(discard(match swing.end {
                SwingEnd::TimeLimit if lowest_b.is_nan() => {
                    DiscardReason::NoDownswing { stopped_s: t_end }
                }
                _ => DiscardReason::HeadTooHigh {
                    lowest_ball_bottom_m: lowest_b,
                    max_tee_height_m: h_max,
                },
            }));
        }
        // The first ground contact after the top ends the usable part.
        let t_ground = match probes.iter().position(|p| p.sole_m < 0.0) {
            Some(0) => Some(grid[0]),
            Some(i) => Some(Self::bisect(grid[i - 1], grid[i], |t| {
                self.probe(&mut w, t).sole_m
            })),
            None => None,
        };
        let usable_end = t_ground.unwrap_or(t_end);
        let band_all = self.intervals(&mut w, &grid, &probes, Level::Band);
        let n_usable = grid.partition_point(|t| *t < usable_end);
        let mut grid_usable = grid[..n_usable].to_vec();
        let mut probes_usable = probes[..n_usable].to_vec();
        if grid_usable.last() != Some(&usable_end) {
            grid_usable.push(usable_end);
            probes_usable.push(self.probe(&mut w, usable_end));
        }
        let band = if grid_usable.len() >= 2 {
            self.intervals(&mut w, &grid_usable, &probes_usable, Level::Band)
        } else {
            Vec::new()
        };
        if band.is_empty() {
            let Some(tg) = t_ground else {
                // The band was never entered with the face moving towards the ball.
                return Err(discard(DiscardReason::HeadTooHigh {
                    lowest_ball_bottom_m: lowest_b.max(h_max),
                    max_tee_height_m: h_max,
                }));
            };
            // How deep the sole goes between the contact and the band (or the end).
            let until = band_all.first().map_or(t_end, |i| i.0.max(tg));
            let depth = grid
                .iter()
                .zip(&probes)
                .filter(|(t, _)| **t >= tg && **t <= until)
                .map(|(_, p)| -p.sole_m)
                .fold(0.0f64, f64::max);
            return Err(discard(DiscardReason::GroundContact {
                time_s: tg,
                depth_m: depth,
            }));
        }
        let near = self.intervals(&mut w, &grid_usable, &probes_usable, Level::Distance);
        if near.is_empty() {
            let best = Self::points_in(&grid_usable, &band)
                .iter()
                .map(|&t| self.probe(&mut w, t).distance_m)
                .fold(f64::NEG_INFINITY, f64::max);
            return Err(discard(DiscardReason::TooCloseToBody {
                best_distance_m: best,
                min_distance_m: self.params.min_ball_distance_m,
            }));
        }
        let feasible = self.intervals(&mut w, &grid_usable, &probes_usable, Level::Face);
        if feasible.is_empty() {
            let best = Self::points_in(&grid_usable, &near)
                .iter()
                .map(|&t| self.probe(&mut w, t).face_rad.abs().to_degrees())
                .fold(f64::INFINITY, f64::min);
            return Err(discard(DiscardReason::FaceTooOpenOrClosed {
                best_face_angle_deg: best,
                max_face_angle_deg: self.params.max_face_angle_deg,
            }));
        }
        times.placement = clock.elapsed();

        // The candidates.
        let mut search = Search {
            model: self,
            striker,
            work: w,
            best: None,
            candidates: Vec::new(),
            first_error: None,
            times,
        };
        let n = self.params.candidate_samples;
        let mut grid_points: Vec<(usize, f64)> = Vec::new();
        for (k, &(a, b)) in feasible.iter().enumerate() {
            if b - a <= 0.0 {
                grid_points.push((k, a));
                continue;
            }
            for i in 0..n {
                grid_points.push((k, a + (b - a) * i as f64 / (n - 1) as f64));
            }
        }
        let carries: Vec<f64> = grid_points
            .iter()
            .map(|&(_, t)| search.carry_at(t))
            .collect();
        let best_i = carries
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.is_nan())
            .fold(None, |acc: Option<(usize, f64)>, (i, &c)| match acc {
                Some((_, bc)) if bc >= c => acc,
                _ => Some((i, c)),
            });
        if let Some((i, _)) = best_i {
            let (k, _) = grid_points[i];
            let lo = if i > 0 && grid_points[i - 1].0 == k {
                grid_points[i - 1].1
            } else {
                grid_points[i].1
            };
            let hi = if i + 1 < grid_points.len() && grid_points[i + 1].0 == k {
                grid_points[i + 1].1
            } else {
                grid_points[i].1
            };
            let tol = self.params.candidate_time_tolerance_s;
            let t_best = grid_points[i].1;
            let at_end = lo == t_best || hi == t_best;
            if at_end && lo < hi {
                // The best sample is an end of its interval. For a unimodal carry, a carry
                // still rising into the end puts the maximum there: one probe `tol` inside.
                let inside = if hi == t_best {
                    t_best - tol
                } else {
                    t_best + tol
                };
                let c_in = search.carry_at(inside);
                if c_in.is_nan() || c_in >= carries[i] {
                    let x = if c_in.is_nan() { t_best } else { inside };
                    search.brent(lo, hi, x, tol);
                }
            } else {
                search.brent(lo, hi, t_best, tol);
            }
        }
        let Search {
            best,
            candidates,
            first_error,
            ..
        } = search;
        let Some(best) = best else {
            return Err(discard(DiscardReason::NoValidStrike {
                message: first_error.unwrap_or_else(|| "no candidate".into()),
            }));
        };
        if let Some(max_fraction) = self.params.max_shaft_deflection_fraction {
            if let Some(p) = peak_shaft_deflection(golfer, swing, best.t_s) {
                let peak_fraction = p.peak_m / golfer.flexible_length_m;
                if peak_fraction > max_fraction {
                    return Err(discard(DiscardReason::ShaftOverDeflected {
                        peak_fraction,
                        time_s: p.time_s,
                        max_fraction,
                    }));
                }
            }
        }
        Ok(DriveOutcome {
            timings: *timings,
            impact_time_s: best.t_s,
            top_of_backswing_time_s: t_top,
            tempo: t_top / (best.t_s - t_top),
            delivery: best.delivery,
            impact: best.impact,
            flight: best.flight,
            ball_position_m: best.ball_centre_W,
            tee_height_m: best.ball_centre_W.z - self.ball_radius_m,
            max_constraint_drift_m: drift,
            feasible_intervals: feasible,
            candidates,
        })
    }

    /// The impact (with history) and flight of the swing's strike at `t` with the ball at
    /// `p_WB`, for reports.
    pub fn strike_with_history(
        &self,
        run: &DriveRun,
        t: f64,
        p_WB: &Vector3<f64>,
    ) -> Result<(Delivery, ImpactOutcome), String> {
        let mb = &run.golfer.multibody;
        let mut state = mb.state();
        let mut scratch = mb.scratch();
        let mut y = vec![0.0; mb.nq() + mb.nv()];
        run.swing.state_at(&run.golfer, t, &mut state, &mut y);
        mb.kinematics(&state, &mut scratch);
        self.striker(&run.golfer, &run.torques)?
            .strike(
                &run.golfer,
                &state,
                &scratch,
                p_WB,
                ImpactRecording::History,
            )
            .map_err(|e| e.to_string())
    }

    /// The shaft's (lead, droop, twist) at every sample of `swing` ([`output::shaft_deflection`]).
    pub fn shaft_deflections(&self, run: &DriveRun, swing: &Swing) -> Vec<[f64; 3]> {
        let g = &run.golfer;
        let mut state = g.multibody.state();
        let mut scratch = g.multibody.scratch();
        swing
            .samples
            .iter()
            .map(|s| {
                state.t = s.t_s;
                state.q.as_mut_slice().copy_from_slice(&s.q);
                state.v.as_mut_slice().copy_from_slice(&s.v);
                g.multibody.kinematics(&state, &mut scratch);
                output::shaft_deflection(g, &scratch)
            })
            .collect()
    }

    /// Warnings about the validity of a flexible-club swing up to `t_stop`: a hosel
    /// deflection (lead or droop, [`output::shaft_deflection`]) beyond 10 % of the shaft's
    /// flexible length leaves the moderate-deflection range of the beam's kinematics (second
    /// order in the slopes; docs/shaft.md), the same rule as the grip-driven runs. Empty for
    /// a rigid club. One kinematics pass per accepted step of the swing.
    pub fn shaft_deflection_warnings(&self, run: &DriveRun, t_stop: f64) -> Vec<String> {
        let length = run.golfer.flexible_length_m;
        let Some(p) = peak_shaft_deflection(&run.golfer, &run.swing, t_stop) else {
            return Vec::new();
        };
        let ratio = p.peak_m / length;
        if ratio > 0.1 {
            vec![format!(
                "peak shaft {} {:.3} m at {:.3} s is {:.0} % of the shaft's flexible \
                 length {length:.3} m: beyond the moderate-deflection range of the beam model \
                 (10 %); the swing loads the shaft harder than the model is valid for",
                p.which,
                p.peak_m,
                p.time_s,
                100.0 * ratio
            )]
        } else {
            Vec::new()
        }
    }

    /// The swing's recorded history up to `t_stop` (every accepted step, the top and the
    /// stop instant) in the form of `golfer::swing`, for CSV and figures. The summary's
    /// "lowest point" is the strike instant `t_stop`.
    pub fn swing_history(&self, run: &DriveRun, t_stop: f64) -> Swing {
        let g = &run.golfer;
        let mb = &g.multibody;
        let mut state = mb.state();
        let mut scratch = mb.scratch();
        let mut y = vec![0.0; mb.nq() + mb.nv()];
        let mut ts: Vec<f64> = run
            .swing
            .solution
            .samples
            .iter()
            .map(|(t, _)| *t)
            .filter(|t| *t < t_stop)
            .collect();
        if let Some(top) = run.swing.top_s {
            let at = ts.partition_point(|t| *t < top);
            if ts.get(at) != Some(&top) && top < t_stop {
                ts.insert(at, top);
            }
        }
        ts.push(t_stop);
        let samples: Vec<_> = ts
            .iter()
            .map(|&t| {
                run.swing.state_at(g, t, &mut state, &mut y);
                g.sample(&run.torques, &state, &mut scratch)
            })
            .collect();
        let (peak_i, peak) = samples
            .iter()
            .enumerate()
            .map(|(i, s)| (i, s.club_speed_mps()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let last = samples.last().expect("at least the stop");
        let top = run.swing.top_s.filter(|t| *t < t_stop);
        let summary = SwingSummary {
            top_of_backswing_time_s: top,
            lowest_point_time_s: Some(t_stop),
            tempo: top.map(|a| a / (t_stop - a)),
            peak_club_speed_mps: peak,
            peak_club_speed_time_s: samples[peak_i].t_s,
            final_club_speed_mps: last.club_speed_mps(),
            final_head_cg_height_m: last.head_cg_m[2],
            final_sole_height_m: last.sole_height_m,
            max_constraint_residual_m: samples
                .iter()
                .fold(0.0f64, |m, s| m.max(s.constraint_residual_m)),
            max_drift_before_projection_m: run.swing.drift.max_before_projection.position_m,
        };
        Swing {
            samples,
            stop: SwingStop::LowestPoint { t_s: t_stop },
            summary,
            drift: run.swing.drift,
            stats: run.swing.solution.stats,
        }
    }
}

/// The best strike so far.
#[derive(Clone)]
struct Best {
    t_s: f64,
    carry_m: f64,
    delivery: Delivery,
    impact: ImpactOutcome,
    flight: FlightOutcome,
    ball_centre_W: Vector3<f64>,
}

/// The largest hosel deflection of a flexible club over the swing's accepted steps before
/// `t_stop`: |lead| or |droop| ([`output::shaft_deflection`]).
struct PeakDeflection {
    peak_m: f64,
    time_s: f64,
    which: &'static str,
}

/// [`PeakDeflection`] of the swing; `None` for a rigid club.
fn peak_shaft_deflection(
    golfer: &GolferModel,
    swing: &DriveSwing,
    t_stop: f64,
) -> Option<PeakDeflection> {
    if golfer.flexible_length_m <= 0.0 {
        return None;
    }
    let mb = &golfer.multibody;
    let nq = mb.nq();
    let mut state = mb.state();
    let mut scratch = mb.scratch();
    let mut peak = PeakDeflection {
        peak_m: 0.0,
        time_s: 0.0,
        which: "lead",
    };
    for (t, y) in swing.solution.samples.iter().filter(|(t, _)| *t <= t_stop) {
        state.t = *t;
        state.q.as_mut_slice().copy_from_slice(&y[..nq]);
        state.v.as_mut_slice().copy_from_slice(&y[nq..]);
        mb.kinematics(&state, &mut scratch);
        let d = output::shaft_deflection(golfer, &scratch);
        for (v, which) in [(d[0], "lead"), (d[1], "droop")] {
            if v.abs() > peak.peak_m {
                peak = PeakDeflection {
                    peak_m: v.abs(),
                    time_s: *t,
                    which,
                };
            }
        }
    }
    Some(peak)
}

struct Search<'a, 'b> {
    model: &'a DriveModel,
    striker: &'a dyn Striker,
    work: Work<'a>,
    best: Option<Best>,
    candidates: Vec<CandidateCarry>,
    first_error: Option<String>,
    times: &'b mut PhaseTimes,
}

impl Search<'_, '_> {
    /// Carry of the strike at `t` [m]; NaN if it failed.
    fn carry_at(&mut self, t: f64) -> f64 {
        if let Some(c) = self.candidates.iter().find(|c| c.t_s == t) {
            return c.carry_m;
        }
        let clock = Instant::now();
        self.work.load(t);
        let g = self.work.golfer;
        let c = g.club_kinematics_from(&self.work.scratch);
        let ball = ball_at_face(g, &c, self.model.ball_radius_m);
        let struck = self.striker.strike(
            g,
            &self.work.state,
            &self.work.scratch,
            &ball.centre_W,
            ImpactRecording::OutcomesOnly,
        );
        self.times.impacts += clock.elapsed();
        let clock = Instant::now();
        let result = struck.map_err(|e| e.to_string()).and_then(|(d, o)| {
            crate::impact::outcome::fly(&self.model.flight, &o)
                .map(|f| (d, o, f))
                .map_err(|e| e.to_string())
        });
        self.times.flights += clock.elapsed();
        let carry = match result {
            Ok((delivery, impact, flight)) => {
                let carry = flight.carry_m;
                if self.best.as_ref().is_none_or(|b| carry > b.carry_m) {
                    self.best = Some(Best {
                        t_s: t,
                        carry_m: carry,
                        delivery,
                        impact,
                        flight,
                        ball_centre_W: ball.centre_W,
                    });
                }
                carry
            }
            Err(e) => {
                self.first_error
                    .get_or_insert(format!("at t = {t:.6} s: {e}"));
                f64::NAN
            }
        };
        self.candidates.push(CandidateCarry {
            t_s: t,
            carry_m: carry,
        });
        carry
    }

    /// Brent's search ([`brent_maximise`]) for the largest carry on `[lo, hi]` from the
    /// evaluated sample `x`; a failed strike counts as minus infinity.
    fn brent(&mut self, lo: f64, hi: f64, x: f64, tol: f64) {
        brent_maximise(
            |t| {
                let c = self.carry_at(t);
                if c.is_nan() {
                    f64::NEG_INFINITY
                } else {
                    c
                }
            },
            lo,
            hi,
            x,
            tol,
        );
    }
}

/// Checks the swing section: `swing.timings` within the bounds of 02-golfer.md.
pub fn validate_swing(swing: &SwingParams, v: &mut Validator) {
    if let Some(t) = &swing.timings {
        t.validate("swing.timings", v);
    }
}
