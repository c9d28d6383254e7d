//! Club-builder ratings computed with a converged Ritz beam: the frequency test (cpm) and the
//! torque test (degrees under 1 ft-lb), plus the modal analysis behind them.
//!
//! Frequency test (docs/shaft.md): the assembled club, butt clamped over its top 5 in
//! (rigid clamp at 0.127 m from the butt), shaft tip in the hosel (last 25.4 mm rigid with
//! the head), the head a rigid body with its offset CG and full inertia, the grip's mass on
//! the shaft, no gravity preload; the reported frequency is that of the lowest mode whose
//! hosel motion lies mainly in the swing plane (`e2`, the face-normal / target direction).
//!
//! Torque test: the bare shaft, butt clamped over its top 5 in, the torque arm clamped over
//! the last 1 in of the tip (the hosel length; span = length - 6 in), 1 ft-lb
//! (1.3558 N m) about the axis; the rating is the relative twist in degrees.

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3};

use super::ritz::{BeamMount, Direction, RitzBeam, ShapeBasis};
use super::{RitzCounts, Shaft};

/// Butt clamp of both tests: the top 5 in [m].
pub const TEST_BUTT_CLAMP_M: f64 = 5.0 * crate::units::M_PER_IN;
/// Tip clamp (torque arm) of the torque test: the last 1 in [m].
pub const TORQUE_TIP_CLAMP_M: f64 = crate::units::M_PER_IN;
/// One foot-pound force [N m] (exact: 0.3048 m x 4.4482216152605 N).
pub const FOOT_POUND_NM: f64 = 0.3048 * 4.448_221_615_260_5;
/// Coordinates used for the ratings (Legendre basis; converged to round-off, docs/shaft.md).
pub const RATING_COUNTS: RitzCounts = RitzCounts::new(3, 8, 8, 8);

/// A rigid body attached at the hosel entry (the beam's end, `s = L`), in beam axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipBody {
    /// Mass [kg].
    pub mass_kg: f64,
    /// CG relative to the attachment point, beam axes [m].
    pub cg_m: Vector3<f64>,
    /// Inertia about the CG, beam axes [kg m^2].
    pub inertia_kg_m2: Matrix3<f64>,
}

impl TipBody {
    /// A point mass at the attachment.
    pub fn point_mass(mass_kg: f64) -> Self {
        Self {
            mass_kg,
            cg_m: Vector3::zeros(),
            inertia_kg_m2: Matrix3::zeros(),
        }
    }

    /// The default 200 g driver head of 08-data.md in the frequency test's beam axes:
    /// `e1` down the shaft axis (butt to head), `e2 = x_H` (swing-plane direction, the face
    /// normal at address), `e3 = e1 x e2` (towards the toe, up). With a 58 deg lie, the CG
    /// 38 mm from the shaft axis of which 20 mm behind it (the axis at `x_H = -15 mm`, the CG
    /// at -35 mm), the CG lies `(0.070, -0.020, 0.0323)` m from the hosel entry; the 70 mm
    /// along the axis is an estimate (hosel entry about 64 mm above the ground, bore 25.4 mm)
    /// until the head model supplies its hosel geometry. Inertia about the CG in H:
    /// `diag(3.2, 2.9, 4.9) 1e-4 kg m^2`, rotated into beam axes.
    pub fn default_driver_head() -> Self {
        let lie = 58f64.to_radians();
        // beam axes in H components
        let e1 = Vector3::new(0.0, -lie.cos(), -lie.sin());
        let e2 = Vector3::new(1.0, 0.0, 0.0);
        let e3 = e1.cross(&e2);
        let r = Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()]);
        let i_h = Matrix3::from_diagonal(&Vector3::new(3.2e-4, 2.9e-4, 4.9e-4));
        let off_axis = (0.038f64.powi(2) - 0.020f64.powi(2)).sqrt();
        Self {
            mass_kg: 0.200,
            cg_m: Vector3::new(0.070, -0.020, off_axis),
            inertia_kg_m2: r * i_h * r.transpose(),
        }
    }

    /// The rigid union of two bodies (same attachment and axes).
    pub fn combined(&self, other: &TipBody) -> TipBody {
        let m = self.mass_kg + other.mass_kg;
        if m == 0.0 {
            return *self;
        }
        let c = (self.cg_m * self.mass_kg + other.cg_m * other.mass_kg) / m;
        let shift = |b: &TipBody| {
            let d = b.cg_m - c;
            b.inertia_kg_m2 + b.mass_kg * (Matrix3::identity() * d.dot(&d) - d * d.transpose())
        };
        TipBody {
            mass_kg: m,
            cg_m: c,
            inertia_kg_m2: shift(self) + shift(other),
        }
    }

    /// 6x6 mass matrix for small motion `(translation, rotation)` of the attachment point.
    pub fn spatial_mass(&self) -> Matrix6<f64> {
        let m = self.mass_kg;
        let cx = self.cg_m.cross_matrix();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-m * cx));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(m * cx));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(self.inertia_kg_m2 - m * cx * cx));
        out
    }
}

/// The 6 x n map from coordinates to the small translation and rotation of the section at `s`.
pub fn section_motion_map(beam: &RitzBeam, s: f64) -> DMatrix<f64> {
    let n = beam.n_coordinates();
    let mut t = DMatrix::zeros(6, n);
    let mut buf = [0.0; super::MAX_COORDINATES_PER_DIRECTION];
    let mut put = |row: usize, dir: Direction, der: usize, sign: f64, t: &mut DMatrix<f64>| {
        let r = beam.range(dir);
        let c = r.len();
        beam.shape(dir, s, der, &mut buf[..c]);
        for (i, col) in r.enumerate() {
            t[(row, col)] = sign * buf[i];
        }
    };
    put(0, Direction::Axial, 0, 1.0, &mut t);
    put(1, Direction::BendingV, 0, 1.0, &mut t);
    put(2, Direction::BendingW, 0, 1.0, &mut t);
    put(3, Direction::Torsion, 0, 1.0, &mut t);
    put(4, Direction::BendingW, 1, -1.0, &mut t);
    put(5, Direction::BendingV, 1, 1.0, &mut t);
    t
}

/// Natural modes of a clamped beam with an optional tip body and extra stiffness.
#[derive(Clone, Debug, PartialEq)]
pub struct Modes {
    /// Angular frequencies, ascending [rad/s].
    pub omega_radps: Vec<f64>,
    /// Mode shapes (columns, mass-normalised).
    pub shapes: DMatrix<f64>,
    /// Modal damping ratios `beta omega / 2` [-].
    pub damping_ratio: Vec<f64>,
}

/// Solves `(K + K_extra) q = omega^2 (M + M_tip) q` by Cholesky reduction.
pub fn modes(
    beam: &RitzBeam,
    tip: Option<&TipBody>,
    extra_stiffness: Option<&DMatrix<f64>>,
) -> Modes {
    let mut m = beam.mass_matrix().clone();
    if let Some(b) = tip {
        let t = section_motion_map(beam, beam.length_m());
        m += t.transpose() * b.spatial_mass() * &t;
    }
    let mut k = beam.stiffness_matrix().clone();
    if let Some(e) = extra_stiffness {
        k += e;
    }
    generalized_eigen(&m, &k, beam.damping_beta_s())
}

fn generalized_eigen(m: &DMatrix<f64>, k: &DMatrix<f64>, beta: f64) -> Modes {
    let (values, shapes) = crate::multibody::generalized_symmetric_eigen(m, k)
        .expect("Ritz mass matrix is symmetric positive definite (validated section properties)");
    let omega: Vec<f64> = values.iter().map(|v| v.max(0.0).sqrt()).collect();
    let damping_ratio = omega.iter().map(|w| 0.5 * beta * w).collect();
    Modes {
        omega_radps: omega,
        shapes,
        damping_ratio,
    }
}

/// The frequency test's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyTest {
    /// Frequency of the swing-plane mode [cycles per minute].
    pub swing_plane_cpm: f64,
    /// Frequency of the lowest mode whose hosel motion is mainly across the swing plane
    /// (`e3`, droop direction) [cpm].
    pub cross_plane_cpm: f64,
    /// Damping ratio of the swing-plane mode `beta omega / 2` [-].
    pub swing_plane_damping_ratio: f64,
}

/// The frequency test of 03-club.md with any head, coordinate count and basis.
pub fn frequency_test_with(
    shaft: &Shaft,
    head: &TipBody,
    counts: RitzCounts,
    basis: ShapeBasis,
) -> FrequencyTest {
    let mount = BeamMount {
        clamp_from_butt_m: TEST_BUTT_CLAMP_M,
        hosel_insertion_m: 0.0254,
    };
    let beam = RitzBeam::from_shaft_with_basis(shaft, mount, counts, basis)
        .expect("the test mount fits any shaft longer than 6 in");
    clamped_club_frequencies(&beam, head)
}

/// Swing-plane and cross-plane frequencies of a clamped beam carrying `head` at its end
/// (the hosel stub is added to the head).
pub fn clamped_club_frequencies(beam: &RitzBeam, head: &TipBody) -> FrequencyTest {
    let stub = beam.hosel_stub();
    let stub_body = TipBody {
        mass_kg: stub.mass_kg,
        cg_m: Vector3::new(stub.centroid_s_m - beam.length_m(), 0.0, 0.0),
        inertia_kg_m2: stub.inertia_kg_m2,
    };
    let tip = head.combined(&stub_body);
    let modes = modes(beam, Some(&tip), None);
    let t = section_motion_map(beam, beam.length_m());
    let mut swing = None;
    let mut cross = None;
    for (c, w) in modes.omega_radps.iter().enumerate() {
        let d: DVector<f64> = &t * modes.shapes.column(c);
        let (dv, dw) = (d[1].abs(), d[2].abs());
        if swing.is_none() && dv > dw {
            swing = Some((c, *w));
        }
        if cross.is_none() && dw >= dv {
            cross = Some(*w);
        }
        if swing.is_some() && cross.is_some() {
            break;
        }
    }
    let cpm = |w: f64| w / (2.0 * std::f64::consts::PI) * 60.0;
    let (ci, ws) = swing.unwrap_or((0, f64::NAN));
    FrequencyTest {
        swing_plane_cpm: cpm(ws),
        cross_plane_cpm: cross.map_or(f64::NAN, cpm),
        swing_plane_damping_ratio: modes.damping_ratio.get(ci).copied().unwrap_or(f64::NAN),
    }
}

/// Swing-plane frequency of the assembled club [cpm], converged beam ([`RATING_COUNTS`]).
pub fn frequency_cpm(shaft: &Shaft, head: &TipBody) -> f64 {
    frequency_test_with(shaft, head, RATING_COUNTS, ShapeBasis::ScaledLegendre).swing_plane_cpm
}

/// Twist under 1 ft-lb with `torsion_count` coordinates [deg].
pub fn torque_rating_deg_with(shaft: &Shaft, torsion_count: usize, basis: ShapeBasis) -> f64 {
    let mount = BeamMount {
        clamp_from_butt_m: TEST_BUTT_CLAMP_M,
        hosel_insertion_m: TORQUE_TIP_CLAMP_M,
    };
    let counts = RitzCounts::new(0, 0, 0, torsion_count);
    let beam = RitzBeam::from_shaft_with_basis(shaft, mount, counts, basis)
        .expect("the test mount fits any shaft longer than 6 in");
    let k = beam.stiffness_matrix().clone();
    let mut f = vec![0.0; torsion_count];
    beam.shape(Direction::Torsion, beam.length_m(), 0, &mut f);
    let f = DVector::from_vec(f) * FOOT_POUND_NM;
    let q = k
        .cholesky()
        .expect("torsional stiffness matrix is positive definite")
        .solve(&f);
    beam.tip(q.as_slice()).twist_rad.to_degrees()
}

/// The torque rating [deg under 1 ft-lb], converged beam ([`RATING_COUNTS`]).
pub fn torque_rating_deg(shaft: &Shaft) -> f64 {
    torque_rating_deg_with(shaft, RATING_COUNTS.torsion, ShapeBasis::ScaledLegendre)
}
