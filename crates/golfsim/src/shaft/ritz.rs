//! The Ritz discretisation of a Rayleigh beam clamped at `s = 0` (the grip point), for the
//! floating-frame formulation (03-club.md, "Beam model").
//!
//! Beam frame: origin at the clamp on the shaft axis, `e1` along the undeformed axis towards
//! the tip, `e2`, `e3` the two bending directions, `s` the distance from the clamp, `L` the
//! flexible length (clamp to hosel entry). With `xi = s / L`:
//!
//! - axial `u(s) = sum_i q_i xi^i` and torsion `phi(s) = sum_i q_i xi^i`, `i = 1..n`;
//! - bending `v(s) = sum_k q_k xi^(k+1)` and `w(s)` alike, `k = 1..n`;
//!
//! so every coordinate is the tip value of its shape (metres or radians). The coordinate
//! vector is `[axial | v | w | torsion]`. Section rotations (small): `(phi, -w', v')` about
//! `(e1, e2, e3)`. Foreshortening: a bent beam's point at `s` moves towards the clamp by
//! `s_f(s) = 1/2 int_0^s (v'^2 + w'^2) ds = 1/2 sum_kl q_k q_l H_kl(s)` (both bending
//! directions), `H_kl(s) = int_0^s psi_k' psi_l' ds = (k+1)(l+1) xi^(k+l+1) / (L (k+l+1))`.
//!
//! All integrals use composite Gauss-Legendre split at the profiles' knots and the grip's
//! end, with enough points to be exact for polynomial (or piecewise cubic) section properties.

use std::ops::Range;

use nalgebra::{DMatrix, DVector, Matrix3};

use super::{quadrature, RitzCounts, Section, Shaft, ShaftParams, MAX_COORDINATES_PER_DIRECTION};
use crate::error::{ValidationError, Validator};

/// Where the flexible beam sits on the shaft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamMount {
    /// Distance from the butt to the clamp (the beam's root) [m]. The shaft above moves
    /// rigidly with the clamp. Default 0.050: the lead hand's grip point (03-club.md).
    pub clamp_from_butt_m: f64,
    /// Length of shaft at the tip held rigidly (inside the hosel) [m]. Default 0.0254
    /// (the 1 in hosel bore, 08-data.md).
    pub hosel_insertion_m: f64,
}

impl Default for BeamMount {
    fn default() -> Self {
        Self {
            clamp_from_butt_m: 0.050,
            hosel_insertion_m: 0.0254,
        }
    }
}

/// A direction of elastic deformation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `u` along `e1`, shapes `xi^i`.
    Axial,
    /// `v` along `e2`, shapes `xi^(k+1)`.
    BendingV,
    /// `w` along `e3`, shapes `xi^(k+1)`.
    BendingW,
    /// `phi` about `e1`, shapes `xi^i`.
    Torsion,
}

impl Direction {
    /// The power of `xi` of the shape of coordinate `index` (0-based).
    pub fn power(self, index: usize) -> usize {
        match self {
            Direction::Axial | Direction::Torsion => index + 1,
            Direction::BendingV | Direction::BendingW => index + 2,
        }
    }
}

/// The polynomial family behind the shapes. Both span the same space per direction
/// (`xi^a * {polynomials of degree < n}`, `a = 1` axial/torsion, `a = 2` bending), so they
/// give the same displacements, frequencies and deflections; only the meaning of a
/// coordinate and the conditioning differ.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShapeBasis {
    /// The spec's Taylor monomials `xi^a, xi^(a+1), ...`: a coordinate is its shape's tip
    /// value. The Gram matrices are Hilbert-like (condition about 40^n): fine for the few
    /// coordinates of a swing, too ill-conditioned beyond about 7 with a heavy tip body.
    #[default]
    Taylor,
    /// `xi^a P_j(2 xi - 1)` with Legendre polynomials `P_j`: the same span, far better
    /// conditioned; used for the converged club-builder ratings and reference solutions.
    ScaledLegendre,
}

impl ShapeBasis {
    /// The most coordinates in one direction that the Taylor basis is used for by
    /// [`ShapeBasis::for_counts`]: beyond, its Gram matrices (condition about `40^n`) cost
    /// steps and then fail with the head on the tip (the example grip-driven swing: 3.6 s at
    /// u0666 against 0.58 s with Legendre shapes, a million steps without finishing at u0900,
    /// a singular mass matrix at u0990; docs/shaft.md).
    pub const TAYLOR_MAX_PER_DIRECTION: usize = 5;

    /// The spec's Taylor monomials while every count is at most
    /// [`Self::TAYLOR_MAX_PER_DIRECTION`], the scaled Legendre shapes of the same span above.
    pub fn for_counts(counts: RitzCounts) -> Self {
        if counts.largest() <= Self::TAYLOR_MAX_PER_DIRECTION {
            ShapeBasis::Taylor
        } else {
            ShapeBasis::ScaledLegendre
        }
    }
}

/// Legendre polynomials and their first two derivatives at `t`, orders `0..n`.
#[inline]
fn legendre_table(n: usize, t: f64, out: &mut [[f64; 3]; MAX_COORDINATES_PER_DIRECTION]) {
    for j in 0..n {
        out[j] = match j {
            0 => [1.0, 0.0, 0.0],
            1 => [t, 1.0, 0.0],
            _ => {
                let k = (j - 1) as f64;
                let (a, b) = (out[j - 1], out[j - 2]);
                [
                    ((2.0 * k + 1.0) * t * a[0] - k * b[0]) / (k + 1.0),
                    b[1] + (2.0 * k + 1.0) * a[0],
                    b[2] + (2.0 * k + 1.0) * a[1],
                ]
            }
        };
    }
}

/// One quadrature point of the beam with its section properties, for any further integral.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadraturePoint {
    /// Distance from the clamp [m].
    pub s_m: f64,
    /// Weight [m].
    pub weight_m: f64,
    /// Section properties there.
    pub section: Section,
}

/// A rigidly held piece of the shaft (above the clamp, or inside the hosel).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidSegment {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centroid's beam coordinate `s` [m] (negative above the clamp; beyond `L` in the hosel).
    pub centroid_s_m: f64,
    /// Inertia about the centroid in beam axes [kg m^2].
    pub inertia_kg_m2: Matrix3<f64>,
}

/// Shape-function integrals for the floating-frame equations (beam coordinates; `mu` the
/// mass per length, `rhoI`, `rhoJ` the section inertia per length about a diameter and about
/// the axis; `phi` axial/torsion shapes, `psi` bending shapes). Vectors and matrices are
/// indexed by coordinate within their direction; bending ones have `max(n_v, n_w)` entries
/// (both directions share the shapes).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeIntegrals {
    /// `int mu ds` [kg].
    pub mass_kg: f64,
    /// `int mu s ds` [kg m].
    pub first_moment_kg_m: f64,
    /// `int mu s^2 ds` [kg m^2].
    pub second_moment_kg_m2: f64,
    /// `int rhoI ds` [kg m^2]: section rotary inertia about a diameter, summed.
    pub diametral_inertia_kg_m2: f64,
    /// `int rhoJ ds` [kg m^2]: inertia about the axis.
    pub polar_inertia_kg_m2: f64,
    /// `int mu phi_i ds`.
    pub axial_mass: DVector<f64>,
    /// `int mu s phi_i ds`.
    pub axial_first_moment: DVector<f64>,
    /// `int mu psi_k ds`.
    pub bending_mass: DVector<f64>,
    /// `int mu s psi_k ds`.
    pub bending_first_moment: DVector<f64>,
    /// `int rhoI psi_k' ds` (section rotation coupling with the frame's rotation).
    pub bending_rotary: DVector<f64>,
    /// `int rhoJ phi_i ds` (twist coupling with the frame's spin about `e1`).
    pub torsion_inertia: DVector<f64>,
    /// `int mu phi_i phi_j ds`.
    pub axial_mass_matrix: DMatrix<f64>,
    /// `int mu psi_k psi_l ds`.
    pub bending_translational_mass: DMatrix<f64>,
    /// `int rhoI psi_k' psi_l' ds` (Rayleigh rotary inertia).
    pub bending_rotary_mass: DMatrix<f64>,
    /// `int rhoJ phi_i phi_j ds`.
    pub torsion_mass: DMatrix<f64>,
    /// `int mu phi_i psi_k ds` (axial-bending products of inertia).
    pub axial_bending_mass: DMatrix<f64>,
    /// `int EA phi_i' phi_j' ds`.
    pub axial_stiffness: DMatrix<f64>,
    /// `int EI psi_k'' psi_l'' ds` (EI scale applied).
    pub bending_stiffness: DMatrix<f64>,
    /// `int GJ phi_i' phi_j' ds`.
    pub torsion_stiffness: DMatrix<f64>,
    /// `H_kl(L) = int_0^L psi_k' psi_l' ds`: tip foreshortening `1/2 q^T H(L) q`, and the
    /// geometric stiffness per newton of tension carried to the tip.
    pub foreshortening_tip: DMatrix<f64>,
    /// `int mu H_kl(s) ds`: the foreshortening's first mass moment; geometric stiffness per
    /// unit axial acceleration field (`N(s) = a int_s^L mu`).
    pub foreshortening_mass: DMatrix<f64>,
    /// `int mu s H_kl(s) ds`: geometric stiffness per `Omega^2` of spin about an axis through
    /// the clamp perpendicular to the beam (`N(s) = Omega^2 int_s^L mu s`).
    pub foreshortening_first_moment: DMatrix<f64>,
}

/// The deflection of one section for a coordinate vector.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionDeflection {
    /// Axial displacement `u` (elastic stretch only) [m].
    pub axial_m: f64,
    /// Foreshortening `s_f(s)` (positive towards the clamp) [m].
    pub foreshortening_m: f64,
    /// Deflection along `e2` [m].
    pub v_m: f64,
    /// Deflection along `e3` [m].
    pub w_m: f64,
    /// Slope `v'` [-] (rotation about `e3`).
    pub v_slope: f64,
    /// Slope `w'` [-] (rotation about `-e2`).
    pub w_slope: f64,
    /// Curvature `v''` [1/m].
    pub v_curvature_per_m: f64,
    /// Curvature `w''` [1/m].
    pub w_curvature_per_m: f64,
    /// Twist `phi` about `e1` [rad].
    pub twist_rad: f64,
    /// Twist rate `phi'` [rad/m].
    pub twist_rate_rad_per_m: f64,
}

/// The compiled Ritz beam: matrices over `[axial | v | w | torsion]`, shape integrals and
/// the rigid stubs. Immutable; build once, share between workers.
#[derive(Clone, Debug, PartialEq)]
pub struct RitzBeam {
    length_m: f64,
    mount: BeamMount,
    counts: RitzCounts,
    basis: ShapeBasis,
    damping_beta_s: f64,
    points: Vec<QuadraturePoint>,
    /// The mass quadrature's points where they differ from `points`.
    mass_points: Option<Vec<QuadraturePoint>>,
    inner_gauss: (Vec<f64>, Vec<f64>),
    mass: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    integrals: ShapeIntegrals,
    butt_stub: RigidSegment,
    hosel_stub: RigidSegment,
}

/// `p! / (p - d)!` (0 if `d > p`).
fn falling(p: usize, d: usize) -> f64 {
    if d > p {
        0.0
    } else {
        ((p - d + 1)..=p).map(|k| k as f64).product()
    }
}

impl RitzBeam {
    /// Validates `params` and builds the beam with `params.coordinates`.
    pub fn new(params: &ShaftParams, mount: BeamMount) -> Result<RitzBeam, ValidationError> {
        let shaft = params.compile()?;
        RitzBeam::from_shaft(&shaft, mount, params.coordinates)
    }

    /// Builds the beam of a compiled shaft with any coordinate counts (Taylor shapes).
    pub fn from_shaft(
        shaft: &Shaft,
        mount: BeamMount,
        counts: RitzCounts,
    ) -> Result<RitzBeam, ValidationError> {
        Self::from_shaft_with_basis(shaft, mount, counts, ShapeBasis::Taylor)
    }

    /// Builds the beam with a chosen shape basis.
    pub fn from_shaft_with_basis(
        shaft: &Shaft,
        mount: BeamMount,
        counts: RitzCounts,
        basis: ShapeBasis,
    ) -> Result<RitzBeam, ValidationError> {
        let total = shaft.length_m();
        let mut v = Validator::new();
        v.at_least("mount.clamp_from_butt_m", mount.clamp_from_butt_m, 0.0);
        v.at_least("mount.hosel_insertion_m", mount.hosel_insertion_m, 0.0);
        counts.validate("coordinates", &mut v);
        let length = total - mount.clamp_from_butt_m - mount.hosel_insertion_m;
        if v.is_clean() && length <= 0.0 {
            v.push(
                "mount",
                format!(
                    "clamp {} m + hosel {} m",
                    mount.clamp_from_butt_m, mount.hosel_insertion_m
                ),
                format!("must leave a flexible length > 0 of the {total} m shaft"),
            );
        }
        v.finish()?;

        let x0 = mount.clamp_from_butt_m;
        let nb = counts.bending_v.max(counts.bending_w);
        let nmax = counts.largest().max(1);
        let degree = shaft.piece_degree() + 2 * nmax + 4;
        let n_gauss = degree.div_ceil(2) + 1;
        let (gx, gw) = quadrature::gauss_legendre(n_gauss);
        let mut edges = vec![x0];
        edges.extend(shaft.breakpoints(x0, x0 + length));
        edges.push(x0 + length);
        let composite = |(gx, gw): &(Vec<f64>, Vec<f64>)| -> Vec<QuadraturePoint> {
            let mut points = Vec::with_capacity(gx.len() * (edges.len() - 1));
            for e in edges.windows(2) {
                let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
                for (x, w) in gx.iter().zip(gw) {
                    let xb = mid + half * x;
                    points.push(QuadraturePoint {
                        s_m: xb - x0,
                        weight_m: w * half,
                        section: shaft.section(xb),
                    });
                }
            }
            points
        };
        let points = composite(&(gx, gw));
        let n_mass = Self::mass_gauss_points(shaft.mass_piece_degrees(), counts).min(n_gauss);
        let mass_points =
            (n_mass < n_gauss).then(|| composite(&quadrature::gauss_legendre(n_mass)));

        let (na, nt) = (counts.axial, counts.torsion);
        let mut ig = ShapeIntegrals {
            mass_kg: 0.0,
            first_moment_kg_m: 0.0,
            second_moment_kg_m2: 0.0,
            diametral_inertia_kg_m2: 0.0,
            polar_inertia_kg_m2: 0.0,
            axial_mass: DVector::zeros(na),
            axial_first_moment: DVector::zeros(na),
            bending_mass: DVector::zeros(nb),
            bending_first_moment: DVector::zeros(nb),
            bending_rotary: DVector::zeros(nb),
            torsion_inertia: DVector::zeros(nt),
            axial_mass_matrix: DMatrix::zeros(na, na),
            bending_translational_mass: DMatrix::zeros(nb, nb),
            bending_rotary_mass: DMatrix::zeros(nb, nb),
            torsion_mass: DMatrix::zeros(nt, nt),
            axial_bending_mass: DMatrix::zeros(na, nb),
            axial_stiffness: DMatrix::zeros(na, na),
            bending_stiffness: DMatrix::zeros(nb, nb),
            torsion_stiffness: DMatrix::zeros(nt, nt),
            foreshortening_tip: DMatrix::zeros(nb, nb),
            foreshortening_mass: DMatrix::zeros(nb, nb),
            foreshortening_first_moment: DMatrix::zeros(nb, nb),
        };
        let l = length;
        let inner_gauss = quadrature::gauss_legendre(nb + 2);
        let mut phi = [[0.0; MAX_COORDINATES_PER_DIRECTION]; 2]; // value, first derivative
        let mut psi = [[0.0; MAX_COORDINATES_PER_DIRECTION]; 3]; // value, first, second
        let mut hbuf = [[0.0; MAX_COORDINATES_PER_DIRECTION]; MAX_COORDINATES_PER_DIRECTION];
        for p in &points {
            let (s, w, sec) = (p.s_m, p.weight_m, p.section);
            let xi = s / l;
            let mu = sec.mass_per_length_kg_per_m;
            for (der, out) in phi.iter_mut().enumerate() {
                fill_shapes(basis, 1, nmax, xi, l, der, out);
            }
            for (der, out) in psi.iter_mut().enumerate() {
                fill_shapes(basis, 2, nmax, xi, l, der, out);
            }
            foreshortening_matrix(basis, nb, xi, l, &inner_gauss, &mut hbuf);
            ig.mass_kg += w * mu;
            ig.first_moment_kg_m += w * mu * s;
            ig.second_moment_kg_m2 += w * mu * s * s;
            ig.diametral_inertia_kg_m2 += w * sec.diametral_inertia_kg_m;
            ig.polar_inertia_kg_m2 += w * sec.polar_inertia_kg_m;
            for i in 0..na {
                ig.axial_mass[i] += w * mu * phi[0][i];
                ig.axial_first_moment[i] += w * mu * s * phi[0][i];
                for j in 0..na {
                    ig.axial_mass_matrix[(i, j)] += w * mu * phi[0][i] * phi[0][j];
                    ig.axial_stiffness[(i, j)] += w * sec.axial_stiffness_n * phi[1][i] * phi[1][j];
                }
                for (k, pk) in psi[0].iter().take(nb).enumerate() {
                    ig.axial_bending_mass[(i, k)] += w * mu * phi[0][i] * pk;
                }
            }
            for i in 0..nt {
                ig.torsion_inertia[i] += w * sec.polar_inertia_kg_m * phi[0][i];
                for j in 0..nt {
                    ig.torsion_mass[(i, j)] += w * sec.polar_inertia_kg_m * phi[0][i] * phi[0][j];
                    ig.torsion_stiffness[(i, j)] +=
                        w * sec.torsional_stiffness_nm2 * phi[1][i] * phi[1][j];
                }
            }
            for k in 0..nb {
                ig.bending_mass[k] += w * mu * psi[0][k];
                ig.bending_first_moment[k] += w * mu * s * psi[0][k];
                ig.bending_rotary[k] += w * sec.diametral_inertia_kg_m * psi[1][k];
                for m in 0..nb {
                    ig.bending_translational_mass[(k, m)] += w * mu * psi[0][k] * psi[0][m];
                    ig.bending_rotary_mass[(k, m)] +=
                        w * sec.diametral_inertia_kg_m * psi[1][k] * psi[1][m];
                    ig.bending_stiffness[(k, m)] +=
                        w * sec.bending_stiffness_nm2 * psi[2][k] * psi[2][m];
                    let h = hbuf[k][m];
                    ig.foreshortening_mass[(k, m)] += w * mu * h;
                    ig.foreshortening_first_moment[(k, m)] += w * mu * s * h;
                }
            }
        }
        foreshortening_matrix(basis, nb, 1.0, l, &inner_gauss, &mut hbuf);
        for (k, row) in hbuf.iter().take(nb).enumerate() {
            for (m, h) in row.iter().take(nb).enumerate() {
                ig.foreshortening_tip[(k, m)] = *h;
            }
        }

        let n = counts.total();
        let mut mass = DMatrix::zeros(n, n);
        let mut stiffness = DMatrix::zeros(n, n);
        let ranges = Self::ranges_of(counts);
        let bend_m = &ig.bending_translational_mass + &ig.bending_rotary_mass;
        for (dir, r) in ranges.iter() {
            let (m_block, k_block) = match dir {
                Direction::Axial => (ig.axial_mass_matrix.clone(), ig.axial_stiffness.clone()),
                Direction::Torsion => (ig.torsion_mass.clone(), ig.torsion_stiffness.clone()),
                Direction::BendingV | Direction::BendingW => {
                    (bend_m.clone(), ig.bending_stiffness.clone())
                }
            };
            let c = r.len();
            mass.view_mut((r.start, r.start), (c, c))
                .copy_from(&m_block.view((0, 0), (c, c)));
            stiffness
                .view_mut((r.start, r.start), (c, c))
                .copy_from(&k_block.view((0, 0), (c, c)));
        }

        let butt_stub = Self::stub(shaft, 0.0, x0, x0);
        let hosel_stub = Self::stub(shaft, x0 + length, total, x0);
        Ok(RitzBeam {
            length_m: length,
            mount,
            counts,
            basis,
            damping_beta_s: shaft.params().damping_beta_s,
            points,
            mass_points,
            inner_gauss,
            mass,
            stiffness,
            integrals: ig,
            butt_stub,
            hosel_stub,
        })
    }

    fn stub(shaft: &Shaft, a: f64, b: f64, x0: f64) -> RigidSegment {
        if b <= a {
            return RigidSegment {
                mass_kg: 0.0,
                centroid_s_m: a - x0,
                inertia_kg_m2: Matrix3::zeros(),
            };
        }
        let pts = shaft.piece_degree().div_ceil(2) + 3;
        let sec = |x: f64| shaft.section(x);
        let m = shaft.integrate(a, b, pts, |x| sec(x).mass_per_length_kg_per_m);
        let c = shaft.integrate(a, b, pts, |x| sec(x).mass_per_length_kg_per_m * x) / m;
        let ia = shaft.integrate(a, b, pts, |x| sec(x).polar_inertia_kg_m);
        let id = shaft.integrate(a, b, pts, |x| {
            let s = sec(x);
            s.diametral_inertia_kg_m + s.mass_per_length_kg_per_m * (x - c).powi(2)
        });
        RigidSegment {
            mass_kg: m,
            centroid_s_m: c - x0,
            inertia_kg_m2: Matrix3::from_diagonal(&nalgebra::Vector3::new(ia, id, id)),
        }
    }

    fn ranges_of(c: RitzCounts) -> [(Direction, Range<usize>); 4] {
        let a = 0..c.axial;
        let v = a.end..a.end + c.bending_v;
        let w = v.end..v.end + c.bending_w;
        let t = w.end..w.end + c.torsion;
        [
            (Direction::Axial, a),
            (Direction::BendingV, v),
            (Direction::BendingW, w),
            (Direction::Torsion, t),
        ]
    }

    /// `H_kl(s) = int_0^s psi_k' psi_l' ds` at `xi = s / L` (0-based `k`, `l`).
    #[inline]
    pub fn h_kl(k: usize, l: usize, xi: f64, length_m: f64) -> f64 {
        let (a, b) = ((k + 2) as f64, (l + 2) as f64);
        let p = k + l + 3; // (k+1) + (l+1) + 1 in 1-based powers
        a * b * xi.powi(p as i32) / (length_m * p as f64)
    }

    /// Flexible length, clamp to hosel entry [m].
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Where the beam sits on the shaft.
    pub fn mount(&self) -> BeamMount {
        self.mount
    }

    /// Coordinates per direction.
    pub fn counts(&self) -> RitzCounts {
        self.counts
    }

    /// Total number of elastic coordinates.
    pub fn n_coordinates(&self) -> usize {
        self.counts.total()
    }

    /// Index range of a direction in the coordinate vector.
    pub fn range(&self, dir: Direction) -> Range<usize> {
        let r = Self::ranges_of(self.counts);
        match dir {
            Direction::Axial => r[0].1.clone(),
            Direction::BendingV => r[1].1.clone(),
            Direction::BendingW => r[2].1.clone(),
            Direction::Torsion => r[3].1.clone(),
        }
    }

    /// Rayleigh mass matrix (translational plus section rotary inertia) of the beam clamped
    /// in a fixed frame [kg, kg m^2 for torsion].
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass
    }

    /// Elastic stiffness matrix (`EI v''^2`, `EI w''^2`, `GJ phi'^2`, `EA u'^2`).
    pub fn stiffness_matrix(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// Damping matrix `beta K`.
    pub fn damping_matrix(&self) -> DMatrix<f64> {
        &self.stiffness * self.damping_beta_s
    }

    /// The stiffness-proportional damping coefficient [s].
    pub fn damping_beta_s(&self) -> f64 {
        self.damping_beta_s
    }

    /// Shape integrals for the floating-frame terms.
    pub fn integrals(&self) -> &ShapeIntegrals {
        &self.integrals
    }

    /// Gauss points per smooth piece that integrate the inertial terms of the beam as a
    /// flexible body exactly where they are polynomials in `s` (docs/shaft.md, "Mass
    /// elements"), for an area of degree `d_a` and an area moment of degree `d_i` on each
    /// piece: the translational terms are the mass per length (degree `d_a`) times products
    /// of two position partials of degree `max(n_a, 2 n_b + 1)` (the foreshortening
    /// `s_f = eta^T H(s) eta / 2`, `H` of degree `2 n_b + 1`, dominates), the rotary ones
    /// the rotary inertia per length (degree `d_i`) times products of two angular partials
    /// of degree `max(n_t, 2 n_b)` (the bend-twist term `int w' v''`). The trigonometric
    /// factors of the exact section rotation are not polynomial; they only weight the small
    /// rotary inertia.
    pub fn mass_gauss_points((d_a, d_i): (usize, usize), counts: RitzCounts) -> usize {
        let nb = counts.bending_v.max(counts.bending_w);
        let position = counts.axial.max(if nb > 0 { 2 * nb + 1 } else { 0 });
        let angle = counts.torsion.max(2 * nb);
        let degree = (d_a + 2 * position).max(d_i + 2 * angle);
        degree / 2 + 1
    }

    /// The quadrature points of the flexible body's mass elements: the
    /// [`mass_gauss_points`](Self::mass_gauss_points) rule on the same pieces, or the
    /// stiffness rule's points where that has fewer (it then leaves the highest foreshortening
    /// terms inexact, as before this rule: `u0555` and up on the default shaft).
    pub fn mass_quadrature_points(&self) -> &[QuadraturePoint] {
        self.mass_points.as_deref().unwrap_or(&self.points)
    }

    /// The quadrature points (with section properties) behind every integral.
    pub fn quadrature_points(&self) -> &[QuadraturePoint] {
        &self.points
    }

    /// The shaft above the clamp (moves with the grip).
    pub fn butt_stub(&self) -> &RigidSegment {
        &self.butt_stub
    }

    /// The shaft inside the hosel (moves with the head).
    pub fn hosel_stub(&self) -> &RigidSegment {
        &self.hosel_stub
    }

    /// Geometric stiffness over the full coordinate vector for an axial force distribution
    /// `N(s)` [N] (tension positive): `int N psi_k' psi_l' ds` in both bending blocks.
    pub fn geometric_stiffness(&self, axial_force_n: impl Fn(f64) -> f64) -> DMatrix<f64> {
        let nb = self.counts.bending_v.max(self.counts.bending_w);
        let mut g = DMatrix::zeros(nb, nb);
        let mut d1 = [0.0; MAX_COORDINATES_PER_DIRECTION];
        for p in &self.points {
            self.shape(Direction::BendingV, p.s_m, 1, &mut d1[..nb]);
            let n = axial_force_n(p.s_m);
            for k in 0..nb {
                for l in 0..nb {
                    g[(k, l)] += p.weight_m * n * d1[k] * d1[l];
                }
            }
        }
        self.bending_blocks(&g)
    }

    /// Places a bending-block matrix (`max(n_v, n_w)` square) into both bending blocks of a
    /// full-size matrix.
    pub fn bending_blocks(&self, block: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.n_coordinates();
        let mut out = DMatrix::zeros(n, n);
        for dir in [Direction::BendingV, Direction::BendingW] {
            let r = self.range(dir);
            let c = r.len();
            out.view_mut((r.start, r.start), (c, c))
                .copy_from(&block.view((0, 0), (c, c)));
        }
        out
    }

    /// The shape basis.
    pub fn basis(&self) -> ShapeBasis {
        self.basis
    }

    /// Fills `out[..count]` with the `derivative`-th `s`-derivative (0, 1 or 2) of the
    /// shapes of `dir` at `s` [m from the clamp]. Never allocates.
    #[inline]
    pub fn shape(&self, dir: Direction, s: f64, derivative: usize, out: &mut [f64]) {
        let a = match dir {
            Direction::Axial | Direction::Torsion => 1,
            Direction::BendingV | Direction::BendingW => 2,
        };
        let mut buf = [0.0; MAX_COORDINATES_PER_DIRECTION];
        let n = out.len();
        fill_shapes(
            self.basis,
            a,
            n,
            s / self.length_m,
            self.length_m,
            derivative,
            &mut buf,
        );
        out.copy_from_slice(&buf[..n]);
    }

    /// `int_0^s w' v'' ds` [rad] for coordinates `q`: the part of the torsion curvature of
    /// the section rotation `R_e3(v') R_e2(-w') R_e1(phi)` (its `e1` component is
    /// `phi' + w' v''`) that the strain energy `GJ phi'^2 / 2` does not see; the head's twist
    /// that bending in two planes adds without torsion strain (docs/shaft.md, "Ritz beam
    /// against the segment chain"). Simpson's rule on 200 intervals (the integrand is a
    /// polynomial of the shape degree).
    pub fn bend_twist_coupling_rad(&self, s: f64, q: &[f64]) -> f64 {
        let m = 200;
        let h = s / m as f64;
        (0..=m)
            .map(|i| {
                let d = self.deflection(i as f64 * h, q);
                let weight = if i == 0 || i == m {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                weight * d.w_slope * d.v_curvature_per_m
            })
            .sum::<f64>()
            * h
            / 3.0
    }

    /// The deflection at `s` for coordinates `q` (length `n_coordinates`). Never allocates.
    pub fn deflection(&self, s: f64, q: &[f64]) -> SectionDeflection {
        debug_assert_eq!(q.len(), self.n_coordinates());
        let mut buf = [0.0; MAX_COORDINATES_PER_DIRECTION];
        let mut sum = |dir: Direction, der: usize| -> f64 {
            let r = self.range(dir);
            let n = r.len();
            self.shape(dir, s, der, &mut buf[..n]);
            q[r].iter().zip(&buf[..n]).map(|(a, b)| a * b).sum()
        };
        let mut d = SectionDeflection {
            axial_m: sum(Direction::Axial, 0),
            v_m: sum(Direction::BendingV, 0),
            v_slope: sum(Direction::BendingV, 1),
            v_curvature_per_m: sum(Direction::BendingV, 2),
            w_m: sum(Direction::BendingW, 0),
            w_slope: sum(Direction::BendingW, 1),
            w_curvature_per_m: sum(Direction::BendingW, 2),
            twist_rad: sum(Direction::Torsion, 0),
            twist_rate_rad_per_m: sum(Direction::Torsion, 1),
            foreshortening_m: 0.0,
        };
        let nb = self.counts.bending_v.max(self.counts.bending_w);
        let mut h = [[0.0; MAX_COORDINATES_PER_DIRECTION]; MAX_COORDINATES_PER_DIRECTION];
        foreshortening_matrix(
            self.basis,
            nb,
            s / self.length_m,
            self.length_m,
            &self.inner_gauss,
            &mut h,
        );
        let mut f = 0.0;
        for dir in [Direction::BendingV, Direction::BendingW] {
            let qb = &q[self.range(dir)];
            for (k, qk) in qb.iter().enumerate() {
                for (m, qm) in qb.iter().enumerate() {
                    f += qk * qm * h[k][m];
                }
            }
        }
        d.foreshortening_m = 0.5 * f;
        d
    }

    /// The deflection at the hosel entry (`s = L`).
    pub fn tip(&self, q: &[f64]) -> SectionDeflection {
        self.deflection(self.length_m, q)
    }
}

/// Shapes `xi^a * b_i(xi)` (`b_i = xi^i` Taylor or `P_i(2 xi - 1)`), `i = 0..n`, and their
/// `der`-th derivative in `s` (`der <= 2`), into `out[..n]`.
#[inline]
fn fill_shapes(
    basis: ShapeBasis,
    a: usize,
    n: usize,
    xi: f64,
    l: f64,
    der: usize,
    out: &mut [f64; MAX_COORDINATES_PER_DIRECTION],
) {
    let scale = l.powi(-(der as i32));
    match basis {
        ShapeBasis::Taylor => {
            for (i, o) in out.iter_mut().take(n).enumerate() {
                let p = a + i;
                *o = if der > p {
                    0.0
                } else {
                    falling(p, der) * xi.powi((p - der) as i32) * scale
                };
            }
        }
        ShapeBasis::ScaledLegendre => {
            let mut pl = [[0.0; 3]; MAX_COORDINATES_PER_DIRECTION];
            legendre_table(n, 2.0 * xi - 1.0, &mut pl);
            // derivatives of xi^a: (xi^a)^(j) for j = 0..=2
            let xa = [
                xi.powi(a as i32),
                a as f64 * xi.powi(a as i32 - 1),
                if a >= 2 {
                    (a * (a - 1)) as f64 * xi.powi(a as i32 - 2)
                } else {
                    0.0
                },
            ];
            let binom = [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 2.0, 1.0]];
            for (i, o) in out.iter_mut().take(n).enumerate() {
                // d/dxi of P(2 xi - 1) brings a factor 2 per derivative
                let q = [pl[i][0], 2.0 * pl[i][1], 4.0 * pl[i][2]];
                let mut v = 0.0;
                for j in 0..=der {
                    v += binom[der][j] * xa[j] * q[der - j];
                }
                *o = v * scale;
            }
        }
    }
}

/// `H_kl(s) = int_0^s psi_k' psi_l' ds` at `xi = s / L` for the bending shapes: closed form
/// for Taylor shapes, Gauss on `[0, s]` (exact, `n + 2` points) otherwise.
#[inline]
fn foreshortening_matrix(
    basis: ShapeBasis,
    nb: usize,
    xi: f64,
    l: f64,
    inner: &(Vec<f64>, Vec<f64>),
    out: &mut [[f64; MAX_COORDINATES_PER_DIRECTION]; MAX_COORDINATES_PER_DIRECTION],
) {
    match basis {
        ShapeBasis::Taylor => {
            for (k, row) in out.iter_mut().take(nb).enumerate() {
                for (m, h) in row.iter_mut().take(nb).enumerate() {
                    *h = RitzBeam::h_kl(k, m, xi, l);
                }
            }
        }
        ShapeBasis::ScaledLegendre => {
            for row in out.iter_mut().take(nb) {
                row[..nb].fill(0.0);
            }
            let mut d1 = [0.0; MAX_COORDINATES_PER_DIRECTION];
            let half = 0.5 * xi;
            for (g, wg) in inner.0.iter().zip(&inner.1) {
                fill_shapes(basis, 2, nb, half * (1.0 + g), l, 1, &mut d1);
                let w = wg * half * l;
                for k in 0..nb {
                    for m in 0..nb {
                        out[k][m] += w * d1[k] * d1[m];
                    }
                }
            }
        }
    }
}
