//! The scenario sections of a drive: `[swing]` (which swing) and `[drive]` (ball placement,
//! discard thresholds, candidate sampling, swing integration).

use serde::{Deserialize, Serialize};

use crate::ode::MethodChoice;

use super::strike::StrikeModel;
use crate::error::Validator;
use crate::golfer::SwingTimings;
use crate::impact::full_club::FullClubShaft;

/// The longest tee the rules allow, 4 in [m].
pub const LONGEST_LEGAL_TEE_M: f64 = 0.1016;

/// Which swing a drive simulates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwingParams {
    /// The thirteen timing variables (02-golfer.md). Default: none given, so `golfsim drive`
    /// uses the stored best swing (`models/best_swing.toml`, written by the optimiser) if there
    /// is one, otherwise the reference timings of 02-golfer.md ([`SwingTimings::default`]).
    pub timings: Option<SwingTimings>,
}

/// Ball placement, discard thresholds, candidate sampling and swing integration of a drive
/// (06-drive-and-optimization.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DriveParams {
    /// Longest tee [m], at most the rules' limit. Default 0.1016 (4 in, the rules' limit).
    pub longest_tee_m: f64,
    /// How deep the tee is pushed into the ground [m]; the ball's lowest point can sit at
    /// most `longest_tee_m - tee_depth_m` above the ground. Default 0: the reference work
    /// teed the ball "as high as possible".
    pub tee_depth_m: f64,
    /// The ball is too close to the body when its centre is less than this far in front of
    /// the golfer's pelvis axis (the `-Y` distance from the vertical through the hip-joint
    /// centre) [m]. Default 0.45: the feet are not modelled; the toes of a driver stance are
    /// about 0.2 m in front of the hip-joint centre and the head needs about 0.12 m behind
    /// the ball (face to heel) plus clearance. An estimate of this model, not a measurement.
    pub min_ball_distance_m: f64,
    /// Largest face angle at impact, open or closed [deg]. Default 10: with the usual
    /// 200-300 rpm of side spin per degree of face-to-path a 10 deg face gives 2000-3000
    /// rpm, a shot that no aim brings back to the fairway. A choice, not a measurement.
    pub max_face_angle_deg: f64,
    /// With a flexible shaft: discard a swing whose shaft's lead or droop exceeds this
    /// fraction of the flexible length before the best strike (`shaft_over_deflected`).
    /// Default none (not checked; `golfsim drive` still warns beyond 0.1, the beam model's
    /// moderate-deflection range, docs/shaft.md). 0.1 keeps an optimisation inside it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_shaft_deflection_fraction: Option<f64>,
    /// Candidate strike instants sampled uniformly over each feasible interval before the
    /// refinement. Default 3: on 390 swings around the stored optimum (two runs of the study,
    /// 90 and 300 swings; spreads 0.02-0.1 of the unit box) 3, 4, 5 and 6 samples all found
    /// the best carry of a 24-sample, 2e-6 s reference to 0.001 yd, and none missed a second
    /// maximum; 3 needs 11-13 % fewer strikes than 4
    /// (`examples/candidate_sampling_study.rs`, docs/drive.md).
    pub candidate_samples: usize,
    /// The refinement (Brent's search on the best bracket) stops when the bracket is
    /// shorter than this [s]. Default 2e-5 (the head moves about 1 mm): the best carry then
    /// changes by less than 0.01 yd (tests/drive.rs).
    pub candidate_time_tolerance_s: f64,
    /// How a strike is computed: `attached` (default: the full-club impact with the golfer
    /// attached) or `free_body` (the free clubhead from its state at the instant).
    pub strike: StrikeModel,
    /// The shaft in the golfer's hands: `rigid` (default), `ritz` (the Ritz beam with
    /// `club.shaft.coordinates`) or `chain` (`chain_segments` spans). The flexible shafts
    /// start in static equilibrium at the address. Default rigid: a flexible shaft makes the
    /// swing's explicit integration far slower (docs/drive.md, measured there).
    pub shaft: FullClubShaft,
    /// Spans of the segment chain with `shaft = "chain"`. Default 20.
    pub chain_segments: usize,
    /// Swing integration: relative tolerance. Default 1e-6: on the fixture swing of
    /// tests/drive.rs the carry differs from rtol 1e-9 by 1.3e-4 m (docs/drive.md).
    pub swing_rtol: f64,
    /// Swing integration: absolute tolerance (rad, rad/s). Default 1e-6.
    pub swing_atol: f64,
    /// Swing integration: largest step [s]. Default 0.01.
    pub swing_max_step_s: f64,
    /// The swing is stopped (and discarded) if it has not struck by then [s]. Default 2.0.
    pub swing_time_limit_s: f64,
    /// Swing integrator. Default `auto`: the explicit Dormand-Prince 5(4) unless the shaft's
    /// stiffest elastic rate exceeds [`crate::ode::STIFF_RATE_PER_S`], then the implicit SDIRK4
    /// (docs/drive.md, "The flexible club in the swing").
    pub swing_method: MethodChoice,
    /// The torso loop is projected back onto its constraint (to 1e-13 m) after a swing step
    /// only once its position residual exceeds this [m]. Default 3e-11: a step adds up to
    /// about 7e-11 m of drift, and every projection costs the explicit method its reused
    /// last evaluation (and the projection's own mass-matrix work); with the trigger the
    /// swing takes about 10 % fewer evaluations and 25 % less time, and the carry moves by
    /// less than the swing tolerance's own error (test in tests/drive.rs, docs/drive.md).
    /// Zero projects after every step.
    pub swing_projection_trigger_m: f64,
    /// The same for the loop's velocity residual [m/s]. Default 3e-10.
    pub swing_projection_trigger_mps: f64,
}

impl Default for DriveParams {
    fn default() -> Self {
        Self {
            longest_tee_m: LONGEST_LEGAL_TEE_M,
            tee_depth_m: 0.0,
            min_ball_distance_m: 0.45,
            max_face_angle_deg: 10.0,
            max_shaft_deflection_fraction: None,
            candidate_samples: 3,
            candidate_time_tolerance_s: 2e-5,
            strike: StrikeModel::Attached,
            shaft: FullClubShaft::Rigid,
            chain_segments: 20,
            swing_rtol: 1e-6,
            swing_atol: 1e-6,
            swing_max_step_s: 0.01,
            swing_time_limit_s: 2.0,
            swing_method: MethodChoice::Auto,
            swing_projection_trigger_m: 3e-11,
            swing_projection_trigger_mps: 3e-10,
        }
    }
}

impl DriveParams {
    /// Highest legal position of the ball's lowest point above the ground [m].
    pub fn max_tee_height_m(&self) -> f64 {
        self.longest_tee_m - self.tee_depth_m
    }

    /// Checks every field; `path` names the section (`drive`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        let p = |f: &str| format!("{path}.{f}");
        let tee = self.longest_tee_m;
        v.satisfies(
            &p("longest_tee_m"),
            tee,
            tee > 0.0 && tee <= LONGEST_LEGAL_TEE_M,
            format!("must be within (0, {LONGEST_LEGAL_TEE_M}] (the rules' longest tee, 4 in)"),
        );
        v.within(&p("tee_depth_m"), self.tee_depth_m, 0.0, self.longest_tee_m);
        v.finite(&p("min_ball_distance_m"), self.min_ball_distance_m);
        v.strictly_within(&p("max_face_angle_deg"), self.max_face_angle_deg, 0.0, 90.0);
        if let Some(f) = self.max_shaft_deflection_fraction {
            v.strictly_within(&p("max_shaft_deflection_fraction"), f, 0.0, 1.0);
        }
        if self.candidate_samples < 2 {
            v.push(
                p("candidate_samples"),
                self.candidate_samples,
                "must be at least 2",
            );
        }
        v.strictly_within(
            &p("candidate_time_tolerance_s"),
            self.candidate_time_tolerance_s,
            0.0,
            0.01,
        );
        if self.chain_segments < 1 {
            v.push(
                p("chain_segments"),
                self.chain_segments,
                "must be at least 1",
            );
        }
        v.strictly_within(&p("swing_rtol"), self.swing_rtol, 1e-14, 1e-3);
        v.within(
            &p("swing_projection_trigger_m"),
            self.swing_projection_trigger_m,
            0.0,
            1e-6,
        );
        v.within(
            &p("swing_projection_trigger_mps"),
            self.swing_projection_trigger_mps,
            0.0,
            1e-4,
        );
        v.strictly_within(&p("swing_atol"), self.swing_atol, 0.0, 1e-3);
        v.strictly_within(&p("swing_max_step_s"), self.swing_max_step_s, 0.0, 0.1);
        v.strictly_within(&p("swing_time_limit_s"), self.swing_time_limit_s, 0.0, 10.0);
    }
}
