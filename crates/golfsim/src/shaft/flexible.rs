//! The Ritz Rayleigh beam as a [`FlexibleBody`] of the multibody engine (03-club.md, "Beam
//! model"; `docs/shaft.md`, "The beam in the engine").
//!
//! The floating frame `F` is the beam's clamp (the grip point): origin on the shaft axis,
//! `e1` along the undeformed axis towards the tip. The elastic coordinates are the
//! [`RitzBeam`]'s, `[axial | v | w | torsion]`. Mass elements:
//!
//! - one per quadrature point of the beam (mass `mu w`, inertia `diag(rhoJ, rhoI, rhoI) w` in
//!   section axes), at `(s + u(s) - s_f(s)) e1 + v(s) e2 + w(s) e3`, with the foreshortening
//!   `s_f(s) = 1/2 int_0^s (v'^2 + w'^2)` (the geometric stiffening) and the section rotation
//!   `R = R_e3(v') R_e2(-w') R_e1(phi - I)`, an exact rotation whose small-angle form is the
//!   beam's `(phi, -w', v')`, with the bend-twist term `I(s) = int_0^s w' v'' ds` (quadratic in
//!   the coordinates, modelled with the foreshortening): the `e1` component of `R^T R'` is
//!   then `phi'`, so `GJ phi'^2 / 2` is the exact torsion energy (without `I` the head turned
//!   by `-I(L)` at no cost in two-plane bending, docs/shaft.md);
//! - the rigid butt stub (above the clamp, fixed in `F`) and the rigid hosel stub (moving
//!   with the tip section), so the body carries the whole shaft and its engine body needs no
//!   mass of its own.
//!
//! One attachment, [`HOSEL_ATTACHMENT`]: the section frame at the hosel entry (`s = L`); the
//! shaft's tip is at `insertion e1` in it. Elastic and damping forces `-(K eta + beta K eta')`
//! with the beam's stiffness matrix, strain energy `eta^T K eta / 2`.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::ritz::{Direction, RitzBeam, SectionDeflection};
use super::{quadrature, MAX_COORDINATES_PER_DIRECTION as MAXN};
use crate::multibody::spatial::sin_cos_small;
use crate::multibody::{Dual2, DualPose, FlexibleBody, MassElement, PoseKinematics};

/// Index of the hosel-entry attachment frame.
pub const HOSEL_ATTACHMENT: usize = 0;

/// Shape values at one point of the beam (precomputed once).
#[derive(Clone, Debug)]
struct PointShapes {
    s_m: f64,
    axial: [f64; MAXN],
    bend: [f64; MAXN],
    bend_slope: [f64; MAXN],
    torsion: [f64; MAXN],
    /// `H_kl(s) = int_0^s psi_k' psi_l' ds`.
    fore: [[f64; MAXN]; MAXN],
    /// `C_kl(s) = int_0^s psi_k' psi_l'' ds` (`k` a `w` shape, `l` a `v` shape): the
    /// bend-twist term `int_0^s w' v'' ds = w^T C v`.
    twist: [[f64; MAXN]; MAXN],
    /// Per elastic coordinate `j`, what a unit value of it adds here to
    /// `(u, v, w, v', -w', phi)` (zero outside its direction): the linear part of the
    /// section's pose as one dense pass over the coordinates.
    per_coordinate: Vec<[f64; 6]>,
}

/// The Ritz beam as a flexible body. Immutable; share it between threads in an `Arc`.
#[derive(Clone, Debug)]
pub struct RitzFlexibleBody {
    beam: RitzBeam,
    n: usize,
    offsets: [usize; 4],
    counts: [usize; 4],
    foreshortening: bool,
    elements: Vec<MassElement>,
    /// Shapes at the beam's quadrature points, then at the tip `s = L`.
    points: Vec<PointShapes>,
    butt_stub_s_m: f64,
    hosel_stub_offset_m: f64,
    stiffness: DMatrix<f64>,
    beta_s: f64,
}

impl RitzFlexibleBody {
    /// The flexible body of a compiled beam (its counts, basis, mount, damping), with one
    /// mass element per point of the beam's mass quadrature
    /// ([`RitzBeam::mass_quadrature_points`]).
    pub fn new(beam: &RitzBeam) -> Self {
        Self::on_points(beam, beam.mass_quadrature_points())
    }

    /// The same body with its mass elements on the (finer or equal) points of the beam's
    /// stiffness quadrature ([`RitzBeam::quadrature_points`]): the cross-check of the mass
    /// quadrature.
    pub fn with_stiffness_quadrature(beam: &RitzBeam) -> Self {
        Self::on_points(beam, beam.quadrature_points())
    }

    fn on_points(beam: &RitzBeam, mass_points: &[super::ritz::QuadraturePoint]) -> Self {
        let c = beam.counts();
        let counts = [c.axial, c.bending_v, c.bending_w, c.torsion];
        let offsets = [
            beam.range(Direction::Axial).start,
            beam.range(Direction::BendingV).start,
            beam.range(Direction::BendingW).start,
            beam.range(Direction::Torsion).start,
        ];
        let nb = c.bending_v.max(c.bending_w);
        let inner = quadrature::gauss_legendre(nb + 2);
        let shapes_at = |s: f64| -> PointShapes {
            let mut p = PointShapes {
                s_m: s,
                axial: [0.0; MAXN],
                bend: [0.0; MAXN],
                bend_slope: [0.0; MAXN],
                torsion: [0.0; MAXN],
                fore: [[0.0; MAXN]; MAXN],
                twist: [[0.0; MAXN]; MAXN],
                per_coordinate: vec![[0.0; 6]; beam.n_coordinates()],
            };
            beam.shape(Direction::Axial, s, 0, &mut p.axial[..c.axial]);
            beam.shape(Direction::BendingV, s, 0, &mut p.bend[..nb]);
            beam.shape(Direction::BendingV, s, 1, &mut p.bend_slope[..nb]);
            beam.shape(Direction::Torsion, s, 0, &mut p.torsion[..c.torsion]);
            for i in 0..c.axial {
                p.per_coordinate[offsets[0] + i][0] = p.axial[i];
            }
            for i in 0..c.bending_v {
                p.per_coordinate[offsets[1] + i][1] = p.bend[i];
                p.per_coordinate[offsets[1] + i][3] = p.bend_slope[i];
            }
            for i in 0..c.bending_w {
                p.per_coordinate[offsets[2] + i][2] = p.bend[i];
                p.per_coordinate[offsets[2] + i][4] = -p.bend_slope[i];
            }
            for i in 0..c.torsion {
                p.per_coordinate[offsets[3] + i][5] = p.torsion[i];
            }
            // H_kl(s) by Gauss on [0, s], exact for the polynomial shapes (degree 2 nb).
            // C_kl(s) alike (degree 2 nb - 1).
            let (mut d1, mut d2) = ([0.0; MAXN], [0.0; MAXN]);
            let half = 0.5 * s;
            for (g, wg) in inner.0.iter().zip(&inner.1) {
                beam.shape(Direction::BendingV, half * (1.0 + g), 1, &mut d1[..nb]);
                beam.shape(Direction::BendingV, half * (1.0 + g), 2, &mut d2[..nb]);
                for k in 0..nb {
                    for l in 0..nb {
                        p.fore[k][l] += wg * half * d1[k] * d1[l];
                        p.twist[k][l] += wg * half * d1[k] * d2[l];
                    }
                }
            }
            p
        };
        let mut elements = Vec::new();
        let mut points = Vec::new();
        for qp in mass_points {
            let w = qp.weight_m;
            let sec = qp.section;
            elements.push(MassElement {
                mass_kg: sec.mass_per_length_kg_per_m * w,
                inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(
                    sec.polar_inertia_kg_m * w,
                    sec.diametral_inertia_kg_m * w,
                    sec.diametral_inertia_kg_m * w,
                )),
            });
            points.push(shapes_at(qp.s_m));
        }
        let l = beam.length_m();
        points.push(shapes_at(l));
        let (butt, hosel) = (beam.butt_stub(), beam.hosel_stub());
        for stub in [butt, hosel] {
            elements.push(MassElement {
                mass_kg: stub.mass_kg,
                inertia_kgm2: stub.inertia_kg_m2,
            });
        }
        Self {
            beam: beam.clone(),
            n: beam.n_coordinates(),
            offsets,
            counts,
            foreshortening: true,
            elements,
            points,
            butt_stub_s_m: butt.centroid_s_m,
            hosel_stub_offset_m: hosel.centroid_s_m - l,
            stiffness: beam.stiffness_matrix().clone(),
            beta_s: beam.damping_beta_s(),
        }
    }

    /// The same body without foreshortening (and without the bend-twist term, the other
    /// quadratic kinematic term): the linear floating-frame model that misses the geometric
    /// stiffening (Kane, Ryan and Banerjee 1987). For comparison only.
    pub fn without_foreshortening(mut self) -> Self {
        self.foreshortening = false;
        self
    }

    /// The same body with another damping coefficient `beta` [s] (0 for conservation tests).
    pub fn with_damping_beta_s(mut self, beta_s: f64) -> Self {
        self.beta_s = beta_s;
        self
    }

    /// The underlying beam.
    pub fn beam(&self) -> &RitzBeam {
        &self.beam
    }

    /// Whether foreshortening is modelled.
    pub fn has_foreshortening(&self) -> bool {
        self.foreshortening
    }

    /// The deflection at the hosel entry for elastic coordinates `eta` (beam frame).
    pub fn tip(&self, eta: &[f64]) -> SectionDeflection {
        self.beam.tip(eta)
    }

    /// The closed-form kinematics of a beam section (pose `k` of `out`): the same pose as
    /// [`section_pose`](Self::section_pose), `R = R_e3(a) R_e2(b) R_e1(c)` with `a = v'`,
    /// `b = -w'`, `c = phi` linear in `eta`, so `omega = a' e3 + b' A2 + c' A3` with
    /// `A2 = R_e3(a) e2`, `A3 = R_e3(a) R_e2(b) e1`, and the origin
    /// `(s + u - s_f, v, w)` with the quadratic foreshortening `s_f = eta^T H eta / 2`.
    fn section_kinematics(
        &self,
        p: &PointShapes,
        eta: &[f64],
        eta_dot: &[f64],
        k: usize,
        work: &mut [f64],
        out: &mut PoseKinematics,
    ) {
        let [_, ov, ow, _] = self.offsets;
        let [_, nv, nw, _] = self.counts;
        let n = self.n;
        // The linear part, (u, v, w, v', -w', phi) and their rates, in one pass.
        let (mut lin, mut rate) = ([0.0; 6], [0.0; 6]);
        for ((pc, e), ed) in p.per_coordinate.iter().zip(eta).zip(eta_dot) {
            for i in 0..6 {
                lin[i] += pc[i] * e;
                rate[i] += pc[i] * ed;
            }
        }
        let [u, v, w, a, b, mut c] = lin;
        let [ud, vd, wd, ad, bd, mut cd] = rate;
        // The bend-twist term: the section turns by phi - w^T C v about its axis, so that
        // its torsion curvature (e1 of R^T R') is phi' and GJ phi'^2 / 2 its exact energy.
        // `corr[j]`: its gradient (C v at the w coordinates, C^T w at the v coordinates).
        // Foreshortening s_f, its gradient `grad[j]` (H v, H w at the bending coordinates),
        // and eta'^T H eta'. Both gradients live in the scratch `work` (`2 n` numbers).
        let (corr, grad) = work[..2 * n].split_at_mut(n);
        corr.fill(0.0);
        grad.fill(0.0);
        let mut c_bias = 0.0;
        let (mut fore, mut fore_dd) = (0.0, 0.0);
        if self.foreshortening {
            for kw in 0..nw {
                for l in 0..nv {
                    let ckl = p.twist[kw][l];
                    corr[ow + kw] += ckl * eta[ov + l];
                    corr[ov + l] += ckl * eta[ow + kw];
                    c_bias -= 2.0 * ckl * eta_dot[ow + kw] * eta_dot[ov + l];
                }
            }
            for kw in 0..nw {
                c -= eta[ow + kw] * corr[ow + kw];
                cd -= eta_dot[ow + kw] * corr[ow + kw];
            }
            for l in 0..nv {
                cd -= eta_dot[ov + l] * corr[ov + l];
            }
            for (o, nd) in [(ov, nv), (ow, nw)] {
                for i in 0..nd {
                    let (mut row, mut row_d) = (0.0, 0.0);
                    for l in 0..nd {
                        row += p.fore[i][l] * eta[o + l];
                        row_d += p.fore[i][l] * eta_dot[o + l];
                    }
                    grad[o + i] = row;
                    fore += 0.5 * eta[o + i] * row;
                    fore_dd += eta_dot[o + i] * row_d;
                }
            }
        }
        // Section angles are small (slopes and twists): the polynomial sine and cosine.
        let (sa, ca) = sin_cos_small(a);
        let (sb, cb) = sin_cos_small(b);
        let (sc, cc) = sin_cos_small(c);
        let rotation = rotation_zyx(sa, ca, sb, cb, sc, cc);
        out.rotation[k] = rotation;
        let axes = SectionAxes::new(sa, ca, &rotation);
        let a3 = axes.a3;
        out.position[k] = Vector3::new(p.s_m + u - fore, v, w);
        let base = k * n;
        let mut fore_d = 0.0;
        for (j, pc) in p.per_coordinate.iter().enumerate() {
            out.partial_angular[base + j] = axes.combine(pc[3], pc[4], pc[5] - corr[j]);
            out.partial_linear[base + j] = Vector3::new(pc[0] - grad[j], pc[1], pc[2]);
            fore_d += grad[j] * eta_dot[j];
        }
        out.angular_velocity[k] = axes.combine(ad, bd, cd);
        out.linear_velocity[k] = Vector3::new(ud - fore_d, vd, wd);
        let a2_dot = Vector3::new(-ca, -sa, 0.0) * ad;
        let a3_dot =
            Vector3::new(-a3.y, a3.x, 0.0) * ad + Vector3::new(-ca * sb, -sa * sb, -cb) * bd;
        out.angular_bias[k] = a2_dot * bd + a3_dot * cd + a3 * c_bias;
        out.linear_bias[k] = Vector3::new(-fore_dd, 0.0, 0.0);
    }

    /// The pose of a beam section in `F` from its precomputed shapes.
    fn section_pose(&self, p: &PointShapes, eta: &[Dual2]) -> DualPose {
        let [oa, ov, ow, ot] = self.offsets;
        let [na, nv, nw, nt] = self.counts;
        let zero = Dual2::default();
        let mut u = zero;
        for i in 0..na {
            u += eta[oa + i] * p.axial[i];
        }
        let (mut v, mut vs, mut w, mut ws, mut phi) = (zero, zero, zero, zero, zero);
        for k in 0..nv {
            v += eta[ov + k] * p.bend[k];
            vs += eta[ov + k] * p.bend_slope[k];
        }
        for k in 0..nw {
            w += eta[ow + k] * p.bend[k];
            ws += eta[ow + k] * p.bend_slope[k];
        }
        for i in 0..nt {
            phi += eta[ot + i] * p.torsion[i];
        }
        let mut fore = zero;
        if self.foreshortening {
            for (o, nd) in [(ov, nv), (ow, nw)] {
                for k in 0..nd {
                    let mut row = zero;
                    for l in 0..nd {
                        row += eta[o + l] * p.fore[k][l];
                    }
                    fore += eta[o + k] * row;
                }
            }
            fore = fore * 0.5;
            for k in 0..nw {
                let mut row = zero;
                for l in 0..nv {
                    row += eta[ov + l] * p.twist[k][l];
                }
                phi -= eta[ow + k] * row;
            }
        }
        let rot = DualPose::rotation_about(&[0.0, 0.0, 1.0], vs)
            .compose(&DualPose::rotation_about(&[0.0, 1.0, 0.0], -ws))
            .compose(&DualPose::rotation_about(&[1.0, 0.0, 0.0], phi));
        DualPose::translation([u - fore + p.s_m, v, w]).compose(&rot)
    }
}

impl FlexibleBody for RitzFlexibleBody {
    fn coordinate_count(&self) -> usize {
        self.n
    }
    fn mass_elements(&self) -> &[MassElement] {
        &self.elements
    }
    fn attachment_count(&self) -> usize {
        1
    }
    fn poses(&self, eta: &[Dual2], out: &mut [DualPose]) {
        let nq = self.points.len() - 1;
        for (o, p) in out.iter_mut().zip(&self.points[..nq]) {
            *o = self.section_pose(p, eta);
        }
        let tip = self.section_pose(&self.points[nq], eta);
        let c = Dual2::constant;
        out[nq] = DualPose::translation([c(self.butt_stub_s_m), c(0.0), c(0.0)]);
        out[nq + 1] = tip.compose(&DualPose::translation([
            c(self.hosel_stub_offset_m),
            c(0.0),
            c(0.0),
        ]));
        out[nq + 2] = tip;
    }
    fn generalized_forces(&self, eta: &[f64], eta_dot: &[f64], out: &mut [f64]) {
        for (r, o) in out.iter_mut().enumerate() {
            let mut f = 0.0;
            for c in 0..self.n {
                f += self.stiffness[(r, c)] * (eta[c] + self.beta_s * eta_dot[c]);
            }
            *o = -f;
        }
    }
    fn strain_energy(&self, eta: &[f64]) -> f64 {
        let mut e = 0.0;
        for r in 0..self.n {
            for c in 0..self.n {
                e += eta[r] * self.stiffness[(r, c)] * eta[c];
            }
        }
        0.5 * e
    }
    fn kinematics(&self, eta: &[f64], eta_dot: &[f64], out: &mut PoseKinematics) -> bool {
        let nq = self.points.len() - 1;
        let mut work = std::mem::take(&mut out.work);
        for k in 0..nq {
            self.section_kinematics(&self.points[k], eta, eta_dot, k, &mut work, out);
        }
        // The tip section (the hosel-entry attachment, pose nq + 2) first; the hosel stub
        // (pose nq + 1) rides on it at `hosel_stub_offset e1`.
        let tip = nq + 2;
        self.section_kinematics(&self.points[nq], eta, eta_dot, tip, &mut work, out);
        out.work = work;
        let n = self.n;
        let butt = nq;
        out.rotation[butt] = Matrix3::identity();
        out.position[butt] = Vector3::new(self.butt_stub_s_m, 0.0, 0.0);
        for j in 0..n {
            out.partial_angular[butt * n + j] = Vector3::zeros();
            out.partial_linear[butt * n + j] = Vector3::zeros();
        }
        for f in [
            &mut out.angular_velocity,
            &mut out.linear_velocity,
            &mut out.angular_bias,
            &mut out.linear_bias,
        ] {
            f[butt] = Vector3::zeros();
        }
        let stub = nq + 1;
        let r = out.rotation[tip];
        let arm = r.column(0) * self.hosel_stub_offset_m;
        out.rotation[stub] = r;
        out.position[stub] = out.position[tip] + arm;
        for j in 0..n {
            let w = out.partial_angular[tip * n + j];
            out.partial_angular[stub * n + j] = w;
            out.partial_linear[stub * n + j] = out.partial_linear[tip * n + j] + w.cross(&arm);
        }
        let (w, a) = (out.angular_velocity[tip], out.angular_bias[tip]);
        out.angular_velocity[stub] = w;
        out.linear_velocity[stub] = out.linear_velocity[tip] + w.cross(&arm);
        out.angular_bias[stub] = a;
        out.linear_bias[stub] = out.linear_bias[tip] + a.cross(&arm) + w.cross(&w.cross(&arm));
        true
    }
}

/// The spin-up benchmark of Kane, Ryan and Banerjee (1987), 03-club.md: a uniform
/// cantilever on a hub spun up about an axis perpendicular to it.
pub mod spin_up {
    use std::sync::Arc;

    use nalgebra::{Matrix3, Vector3};

    use super::RitzFlexibleBody;
    use crate::error::ValidationError;
    use crate::multibody::{
        BodyDescription, FlexibleBodySpec, JointDescription, JointKind, Multibody,
        MultibodyDescription, MultibodyError, MultibodySystem, PoseSample, PoseTrajectory,
        PrescribedMotion, State, WORLD,
    };
    use crate::ode::{integrate, Record, SolverError, SolverOptions};
    use crate::shaft::chain::{ChainJoints, ChainOptions, SegmentChain};
    use crate::shaft::ritz::{BeamMount, RitzBeam, ShapeBasis};
    use crate::shaft::{GripParams, Profile, RitzCounts, ShaftParams};

    /// The benchmark's beam: `L = 10 m`, `EI = 1.4e4 N m^2`, `EA = 2.8e7 N`, `1.2 kg/m`
    /// (`E = 70 GPa`, `A = 4e-4 m^2`, `I = 2e-7 m^4`, `rho = 3000 kg/m^3`: Rayleigh rotary
    /// inertia `rho I = 6e-4 kg m`), `GJ = 1.0e4 N m^2` (not part of the benchmark: the
    /// in-plane problem does not twist), no grip, no damping.
    pub fn beam_params() -> ShaftParams {
        ShaftParams {
            length_m: 10.0,
            density_kg_per_m3: 3000.0,
            area_m2: Profile::constant(4e-4),
            area_moment_m4: Profile::constant(2e-7),
            bending_stiffness_nm2: Profile::constant(1.4e4),
            torsional_stiffness_nm2: Profile::constant(1.0e4),
            axial_stiffness_n: Profile::constant(2.8e7),
            damping_beta_s: 0.0,
            grip: GripParams {
                mass_kg: 0.0,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// The hub's rotation about `e3`: `theta(t) = (w_s/T)(t^2/2 + (T/(2 pi))^2 (cos(2 pi t/T)
    /// - 1))` for `t <= T`, then the constant rate `w_s`.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub struct SpinUpHub {
        /// Final spin rate `w_s` [rad/s]. Benchmark: 6 (also 10).
        pub final_rate_radps: f64,
        /// Spin-up time `T` [s]. Benchmark: 15.
        pub spin_up_time_s: f64,
    }

    impl SpinUpHub {
        /// `(theta, theta', theta'')` at `t`.
        pub fn angle(&self, t: f64) -> (f64, f64, f64) {
            let (ws, tt) = (self.final_rate_radps, self.spin_up_time_s);
            if t <= tt {
                let a = 2.0 * std::f64::consts::PI / tt;
                let (s, c) = (a * t).sin_cos();
                (
                    ws / tt * (0.5 * t * t + (c - 1.0) / (a * a)),
                    ws / tt * (t - s / a),
                    ws / tt * (1.0 - c),
                )
            } else {
                (ws * (t - 0.5 * tt), ws, 0.0)
            }
        }
    }

    impl PoseTrajectory for SpinUpHub {
        fn sample(&self, t_s: f64) -> PoseSample {
            let (th, w, a) = self.angle(t_s);
            let (s, c) = th.sin_cos();
            PoseSample {
                position_m: Vector3::zeros(),
                velocity_mps: Vector3::zeros(),
                acceleration_mps2: Vector3::zeros(),
                rotation: Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
                angular_velocity_radps: Vector3::new(0.0, 0.0, w),
                angular_acceleration_radps2: Vector3::new(0.0, 0.0, a),
            }
        }
    }

    /// Why a spin-up run failed.
    #[derive(Debug, thiserror::Error)]
    pub enum SpinUpError {
        /// The beam's parameters.
        #[error(transparent)]
        Shaft(#[from] ValidationError),
        /// The multibody model.
        #[error(transparent)]
        Model(#[from] MultibodyError),
        /// The integration.
        #[error(transparent)]
        Solver(#[from] SolverError),
    }

    /// Which discretisation to run.
    #[derive(Clone, Copy, Debug, PartialEq)]
    pub enum Discretisation {
        /// The Ritz beam with `n` in-plane bending coordinates (`u0n00`, scaled-Legendre
        /// shapes), with or without foreshortening.
        Ritz {
            /// Bending coordinates in the plane of the spin.
            coordinates: usize,
            /// Whether foreshortening is modelled.
            foreshortening: bool,
        },
        /// The planar segment chain with `segments` spans.
        Chain {
            /// Number of spans.
            segments: usize,
        },
    }

    /// A spin-up history: the in-plane tip deflection (along the hub's `e2`, the direction of
    /// rotation positive) at uniform sample times.
    #[derive(Clone, Debug, PartialEq)]
    pub struct SpinUpHistory {
        /// Sample times [s].
        pub times_s: Vec<f64>,
        /// Tip deflection [m].
        pub tip_m: Vec<f64>,
        /// Accepted integration steps.
        pub steps: usize,
    }

    impl SpinUpHistory {
        /// Largest `|tip|` [m].
        pub fn peak_m(&self) -> f64 {
            self.tip_m.iter().fold(0.0f64, |a, b| a.max(b.abs()))
        }
    }

    fn hub_body(hub: SpinUpHub, name: &str) -> BodyDescription {
        BodyDescription::new(
            name,
            WORLD,
            JointDescription::new(
                "hub",
                JointKind::Prescribed {
                    motion: PrescribedMotion::Custom(Arc::new(hub)),
                },
                [0.0; 3],
            ),
            0.0,
            [0.0; 3],
            [[0.0; 3]; 3],
        )
    }

    /// Runs the benchmark to `t_end_s` at `rtol` (atol `rtol * 1e-2` m), sampling every
    /// `sample_dt_s`.
    pub fn simulate(
        discretisation: Discretisation,
        hub: SpinUpHub,
        t_end_s: f64,
        sample_dt_s: f64,
        rtol: f64,
    ) -> Result<SpinUpHistory, SpinUpError> {
        let shaft = beam_params().compile()?;
        let mount = BeamMount {
            clamp_from_butt_m: 0.0,
            hosel_insertion_m: 0.0,
        };
        enum Tip {
            Ritz(Arc<RitzFlexibleBody>, usize),
            Chain(usize, Vector3<f64>),
        }
        let (model, tip) = match discretisation {
            Discretisation::Ritz {
                coordinates,
                foreshortening,
            } => {
                let beam = RitzBeam::from_shaft_with_basis(
                    &shaft,
                    mount,
                    RitzCounts::new(0, coordinates, 0, 0),
                    ShapeBasis::ScaledLegendre,
                )?;
                let mut body = RitzFlexibleBody::new(&beam);
                if !foreshortening {
                    body = body.without_foreshortening();
                }
                let body = Arc::new(body);
                let d = MultibodyDescription {
                    gravity_mps2: [0.0; 3],
                    bodies: vec![hub_body(hub, "beam")],
                    ..Default::default()
                };
                let model = Multibody::with_flexible_bodies(
                    &d,
                    &[FlexibleBodySpec {
                        body: "beam".into(),
                        model: body.clone(),
                        children: vec![],
                    }],
                )?;
                let q0 = model.elastic_coordinate("beam", 0)?.0;
                (model, Tip::Ritz(body, q0))
            }
            Discretisation::Chain { segments } => {
                let chain = SegmentChain::new(
                    &shaft,
                    mount,
                    0.0,
                    &ChainOptions {
                        segments,
                        joints: ChainJoints::Planar,
                        prefix: String::new(),
                    },
                    WORLD,
                    JointDescription::new(
                        "hub",
                        JointKind::Prescribed {
                            motion: PrescribedMotion::Custom(Arc::new(hub)),
                        },
                        [0.0; 3],
                    ),
                )?;
                let (tip_body, tip_at) = (chain.tip_body.clone(), chain.tip_position_m);
                let model = Multibody::new(&chain.into_description([0.0; 3]))?;
                let i = model
                    .body_index(&tip_body)
                    .expect("the chain's tip body is in its model");
                (model, Tip::Chain(i, Vector3::from(tip_at)))
            }
        };
        let mut sys = MultibodySystem::new(&model);
        let st = State {
            t: 0.0,
            q: model.neutral_configuration(),
            v: nalgebra::DVector::zeros(model.nv()),
        };
        let y0 = sys.y_from_state(&st);
        let opts = SolverOptions {
            rtol,
            atol: rtol * 1e-2,
            record: Record::Dense,
            ..Default::default()
        };
        let sol = integrate(&mut sys, 0.0, &y0, t_end_s, &opts)?;
        let samples = (t_end_s / sample_dt_s).round() as usize;
        let mut y = vec![0.0; y0.len()];
        let mut out = SpinUpHistory {
            times_s: Vec::with_capacity(samples + 1),
            tip_m: Vec::with_capacity(samples + 1),
            steps: sol.stats.accepted_steps,
        };
        let nq = model.nq();
        for k in 0..=samples {
            let t = (k as f64 * sample_dt_s).min(t_end_s);
            sol.interpolate(t, &mut y)?;
            let tip = match &tip {
                Tip::Ritz(body, q0) => body.tip(&y[*q0..*q0 + body.beam().n_coordinates()]).v_m,
                Tip::Chain(i, at) => {
                    // Hub at its t = 0 pose (identity): the tip in the hub frame.
                    let q = nalgebra::DVector::from_column_slice(&y[..nq]);
                    let (r, p) = model.body_pose_at(&q, *i);
                    (r * at + p)[1]
                }
            };
            out.times_s.push(t);
            out.tip_m.push(tip);
        }
        Ok(out)
    }
}

/// The axes of a section's three angle rates in `F`: `a1 = e3`, `a2 = R_z(a) e2 =
/// (-sin a, cos a, 0)`, `a3 = R_z(a) R_y(b) e1`.
struct SectionAxes {
    sa: f64,
    ca: f64,
    a3: Vector3<f64>,
}

impl SectionAxes {
    /// From `sin a`, `cos a` and the section's rotation `R_z(a) R_y(b) R_x(c)`, whose first
    /// column is `a3 = (cos a cos b, sin a cos b, -sin b)` (`R_x` leaves `e1` alone).
    #[inline]
    fn new(sa: f64, ca: f64, rotation: &Matrix3<f64>) -> Self {
        Self {
            sa,
            ca,
            a3: rotation.column(0).into_owned(),
        }
    }

    /// `a1 x1 + a2 x2 + a3 x3`, written out: the same numbers as the three vector products
    /// and sums (the zero components of `a1` and `a2` add nothing), with 5 multiplications
    /// instead of 9 and 3 additions instead of 6.
    #[inline]
    fn combine(&self, x1: f64, x2: f64, x3: f64) -> Vector3<f64> {
        let a3 = &self.a3;
        Vector3::new(
            -self.sa * x2 + a3.x * x3,
            self.ca * x2 + a3.y * x3,
            x1 + a3.z * x3,
        )
    }
}

/// `R_z(a) R_y(b) R_x(c)` from the sines and cosines, written out: the same numbers as the
/// two 3 x 3 products (every entry of those sums at most two nonzero terms, and their zero
/// terms add nothing), with 14 multiplications instead of 54.
#[inline]
fn rotation_zyx(sa: f64, ca: f64, sb: f64, cb: f64, sc: f64, cc: f64) -> Matrix3<f64> {
    let (ca_sb, sa_sb) = (ca * sb, sa * sb);
    Matrix3::new(
        ca * cb,
        -sa * cc + ca_sb * sc,
        sa * sc + ca_sb * cc,
        sa * cb,
        ca * cc + sa_sb * sc,
        -ca * sc + sa_sb * cc,
        -sb,
        cb * sc,
        cb * cc,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The two products `R_z(a) R_y(b) R_x(c)` as nalgebra forms them (the former code).
    fn by_products(sa: f64, ca: f64, sb: f64, cb: f64, sc: f64, cc: f64) -> Matrix3<f64> {
        let rz = Matrix3::new(ca, -sa, 0.0, sa, ca, 0.0, 0.0, 0.0, 1.0);
        let ry = Matrix3::new(cb, 0.0, sb, 0.0, 1.0, 0.0, -sb, 0.0, cb);
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cc, -sc, 0.0, sc, cc);
        rz * ry * rx
    }

    #[test]
    fn rotation_zyx_equals_the_two_matrix_products_to_the_bit() {
        // Section angles from small (slopes of a bent shaft) to a full turn, both signs, and
        // the exact zeros of an undeflected section.
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let mut angles = vec![[0.0, 0.0, 0.0], [0.0, 0.1, 0.0], [-0.2, 0.0, 0.3]];
        for i in 0..20_000 {
            let scale = [1e-6, 1e-3, 0.1, std::f64::consts::PI][i % 4];
            angles.push(std::array::from_fn(|_| rng.gen_range(-scale..scale)));
        }
        let mut nonzero_entries = 0;
        for [a, b, c] in angles {
            let ((sa, ca), (sb, cb), (sc, cc)) = (a.sin_cos(), b.sin_cos(), c.sin_cos());
            let written = rotation_zyx(sa, ca, sb, cb, sc, cc);
            let products = by_products(sa, ca, sb, cb, sc, cc);
            for (x, y) in written.iter().zip(products.iter()) {
                // Equal values; a zero may differ in sign only (a sum of signed zeros).
                assert!(
                    x == y && (x.to_bits() == y.to_bits() || *x == 0.0),
                    "angles ({a}, {b}, {c}): {x:e} written out, {y:e} by the products"
                );
                nonzero_entries += usize::from(*x != 0.0);
            }
        }
        assert!(nonzero_entries > 9 * 19_000, "{nonzero_entries}");
    }

    #[test]
    fn section_axes_combination_equals_the_vector_sums_to_the_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(22);
        for i in 0..20_000 {
            let scale = [1e-6, 1e-3, 0.1, std::f64::consts::PI][i % 4];
            let (a, b) = (rng.gen_range(-scale..scale), rng.gen_range(-scale..scale));
            let x: [f64; 3] = std::array::from_fn(|_| rng.gen_range(-10.0..10.0));
            let ((sa, ca), (sb, cb)) = (a.sin_cos(), b.sin_cos());
            let (sc, cc) = rng.gen_range(-scale..scale).sin_cos();
            let axes = SectionAxes::new(sa, ca, &rotation_zyx(sa, ca, sb, cb, sc, cc));
            let a1 = Vector3::new(0.0, 0.0, 1.0);
            let a2 = Vector3::new(-sa, ca, 0.0);
            let a3 = Vector3::new(ca * cb, sa * cb, -sb);
            let sums = a1 * x[0] + a2 * x[1] + a3 * x[2];
            let written = axes.combine(x[0], x[1], x[2]);
            for (p, q) in written.iter().zip(sums.iter()) {
                assert!(
                    p.to_bits() == q.to_bits(),
                    "angles ({a}, {b}), rates {x:?}: {p:e} written out, {q:e} by the sums"
                );
            }
        }
    }
}
