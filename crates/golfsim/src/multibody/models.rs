//! Reference models for tests, benchmarks and the cross-check against other engines.

use nalgebra::{DVector, Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::description::{
    diagonal_inertia, BodyDescription, ConstraintDescription, JointDescription, JointKind,
    MultibodyDescription, WORLD,
};
use super::dynamics::State;
use super::model::Multibody;

/// Inertia tensor of a uniform slender cylinder of mass `m`, length `l`, radius `r` along `z`.
pub fn rod_inertia(mass_kg: f64, length_m: f64, radius_m: f64) -> [[f64; 3]; 3] {
    let transverse = mass_kg * (3.0 * radius_m * radius_m + length_m * length_m) / 12.0;
    diagonal_inertia(transverse, transverse, 0.5 * mass_kg * radius_m * radius_m)
}

/// A compound pendulum: a rod of `length_m` hanging from a revolute joint about world `Y` at the
/// origin, centre of mass at `-length_m / 2` along `z`.
pub fn pendulum(mass_kg: f64, length_m: f64) -> MultibodyDescription {
    MultibodyDescription {
        bodies: vec![BodyDescription::new(
            "rod",
            WORLD,
            JointDescription::new(
                "pivot",
                JointKind::Revolute {
                    axis: [0.0, 1.0, 0.0],
                },
                [0.0; 3],
            ),
            mass_kg,
            [0.0, 0.0, -0.5 * length_m],
            rod_inertia(mass_kg, length_m, 0.01),
        )],
        ..Default::default()
    }
}

/// Parameters of a planar double pendulum (rods hanging along `-z`, joints about `Y`).
#[derive(Clone, Copy, Debug)]
pub struct DoublePendulum {
    /// Link masses [kg].
    pub mass_kg: [f64; 2],
    /// Link lengths (joint to joint) [m].
    pub length_m: [f64; 2],
    /// Distance from each link's joint to its centre of mass [m].
    pub com_m: [f64; 2],
    /// Moment of inertia of each link about its centre of mass, about `Y` [kg m^2].
    pub inertia_kgm2: [f64; 2],
}

impl Default for DoublePendulum {
    fn default() -> Self {
        Self {
            mass_kg: [1.0, 0.8],
            length_m: [0.6, 0.5],
            com_m: [0.3, 0.25],
            inertia_kgm2: [0.03, 0.017],
        }
    }
}

impl DoublePendulum {
    /// The model description.
    pub fn description(&self) -> MultibodyDescription {
        let link = |k: usize| {
            let i = self.inertia_kgm2[k];
            diagonal_inertia(i, i, 0.1 * i)
        };
        MultibodyDescription {
            bodies: vec![
                BodyDescription::new(
                    "link1",
                    WORLD,
                    JointDescription::new(
                        "j1",
                        JointKind::Revolute {
                            axis: [0.0, 1.0, 0.0],
                        },
                        [0.0; 3],
                    ),
                    self.mass_kg[0],
                    [0.0, 0.0, -self.com_m[0]],
                    link(0),
                ),
                BodyDescription::new(
                    "link2",
                    "link1",
                    JointDescription::new(
                        "j2",
                        JointKind::Revolute {
                            axis: [0.0, 1.0, 0.0],
                        },
                        [0.0, 0.0, -self.length_m[0]],
                    ),
                    self.mass_kg[1],
                    [0.0, 0.0, -self.com_m[1]],
                    link(1),
                ),
            ],
            ..Default::default()
        }
    }

    /// Joint accelerations from the hand-derived Lagrange equations (absolute angles
    /// `phi1 = q1`, `phi2 = q1 + q2`), given joint torques `tau` and gravity `g` (m/s^2, > 0 down).
    pub fn hand_derived_accelerations(
        &self,
        q: [f64; 2],
        v: [f64; 2],
        tau: [f64; 2],
        g: f64,
    ) -> [f64; 2] {
        let [m1, m2] = self.mass_kg;
        let l1 = self.length_m[0];
        let [d1, d2] = self.com_m;
        let [i1, i2] = self.inertia_kgm2;
        let (p1, p2) = (q[0], q[0] + q[1]);
        let (w1, w2) = (v[0], v[0] + v[1]);
        let c = (p1 - p2).cos();
        let s = (p1 - p2).sin();
        let a11 = m1 * d1 * d1 + i1 + m2 * l1 * l1;
        let a12 = m2 * l1 * d2 * c;
        let a22 = m2 * d2 * d2 + i2;
        let b1 = tau[0] - tau[1] - m2 * l1 * d2 * s * w2 * w2 - (m1 * d1 + m2 * l1) * g * p1.sin();
        let b2 = tau[1] + m2 * l1 * d2 * s * w1 * w1 - m2 * g * d2 * p2.sin();
        let det = a11 * a22 - a12 * a12;
        let f1 = (a22 * b1 - a12 * b2) / det;
        let f2 = (a11 * b2 - a12 * b1) / det;
        [f1, f2 - f1]
    }
}

/// A serial chain of `n` rods of length 0.3 m with revolute joints whose axes cycle through
/// `x`, `y`, `z` (a spatial chain with coupled dynamics).
pub fn chain(n: usize) -> MultibodyDescription {
    let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut bodies = Vec::with_capacity(n);
    for i in 0..n {
        let parent = if i == 0 {
            WORLD.to_string()
        } else {
            format!("link{}", i - 1)
        };
        let offset = if i == 0 { [0.0; 3] } else { [0.0, 0.0, -0.3] };
        let mut b = BodyDescription::new(
            &format!("link{i}"),
            &parent,
            JointDescription::new(
                &format!("joint{i}"),
                JointKind::Revolute { axis: axes[i % 3] },
                offset,
            ),
            1.0 + 0.1 * i as f64,
            [0.02, -0.01, -0.15],
            rod_inertia(1.0 + 0.1 * i as f64, 0.3, 0.05),
        );
        b.inertia_kgm2[0][1] = 0.0003;
        b.inertia_kgm2[1][0] = 0.0003;
        bodies.push(b);
    }
    MultibodyDescription {
        bodies,
        ..Default::default()
    }
}

/// A lead arm: a universal joint at the shoulder, then a revolute forearm rotation and a
/// revolute wrist with a hand and a rigid club (a tree for the cross-check).
pub fn arm_with_universal() -> MultibodyDescription {
    MultibodyDescription {
        bodies: vec![
            BodyDescription::new(
                "upper_arm",
                WORLD,
                JointDescription {
                    name: "shoulder".into(),
                    kind: JointKind::Universal {
                        first_axis: [0.0, 0.0, 1.0],
                        second_axis: [1.0, 0.0, 0.0],
                    },
                    position_m: [0.0, 0.2, 1.4],
                    orientation_wxyz: [0.96, 0.0, 0.28, 0.0],
                },
                2.0,
                [0.0, 0.0, -0.15],
                [
                    [0.014, 0.0005, 0.0],
                    [0.0005, 0.013, 0.0002],
                    [0.0, 0.0002, 0.002],
                ],
            ),
            BodyDescription::new(
                "forearm",
                "upper_arm",
                JointDescription::new(
                    "forearm_rotation",
                    JointKind::Revolute {
                        axis: [0.0, 0.0, 1.0],
                    },
                    [0.0, 0.0, -0.3],
                ),
                1.2,
                [0.0, 0.005, -0.12],
                [
                    [0.007, 0.0, 0.0003],
                    [0.0, 0.0065, 0.0],
                    [0.0003, 0.0, 0.001],
                ],
            ),
            BodyDescription::new(
                "hand_and_club",
                "forearm",
                JointDescription::new(
                    "wrist",
                    JointKind::Revolute {
                        axis: [0.0, 1.0, 0.0],
                    },
                    [0.0, 0.0, -0.27],
                ),
                0.75,
                [0.05, 0.0, -0.45],
                [
                    [0.07, 0.0005, 0.002],
                    [0.0005, 0.071, 0.001],
                    [0.002, 0.001, 0.004],
                ],
            ),
        ],
        ..Default::default()
    }
}

/// A planar four-bar linkage in the `xz` plane (revolute joints about `Y`): crank (0.2 m) at
/// the origin, coupler (0.5 m), rocker (0.4 m) pivoted at `(0.45, 0, 0)`; the coupler's end is
/// pinned to the rocker's end by a point constraint. The initial angles close the loop
/// (found by Newton's method); the state is returned with the description.
pub fn four_bar() -> (MultibodyDescription, [f64; 3]) {
    let (a, b, c, d) = (0.2, 0.5, 0.4, 0.45);
    let rod = |name: &str, parent: &str, joint: &str, pos: [f64; 3], len: f64, m: f64| {
        BodyDescription::new(
            name,
            parent,
            JointDescription::new(
                joint,
                JointKind::Revolute {
                    axis: [0.0, 1.0, 0.0],
                },
                pos,
            ),
            m,
            [len / 2.0, 0.0, 0.0],
            rod_inertia_x(m, len),
        )
    };
    let desc = MultibodyDescription {
        bodies: vec![
            rod("crank", WORLD, "crank_pivot", [0.0; 3], a, 0.5),
            rod("coupler", "crank", "crank_coupler", [a, 0.0, 0.0], b, 1.0),
            rod("rocker", WORLD, "rocker_pivot", [d, 0.0, 0.0], c, 0.8),
        ],
        constraints: vec![ConstraintDescription::PointCoincident {
            name: "coupler_rocker_pin".into(),
            body_a: "coupler".into(),
            point_a_m: [b, 0.0, 0.0],
            body_b: "rocker".into(),
            point_b_m: [c, 0.0, 0.0],
        }],
        ..Default::default()
    };
    // Closure: crank at angle t1 (rotation about +Y takes +x to (cos, 0, -sin)).
    let t1: f64 = 1.2;
    let p = |t: f64, l: f64| Vector3::new(l * t.cos(), 0.0, -l * t.sin());
    let crank_end = p(t1, a);
    // Solve for absolute coupler angle t2 and rocker angle t3.
    let (mut t2, mut t3) = (0.3f64, 1.5f64);
    for _ in 0..50 {
        let r = crank_end + p(t2, b) - (Vector3::new(d, 0.0, 0.0) + p(t3, c));
        let j = nalgebra::Matrix2::new(-b * t2.sin(), c * t3.sin(), -b * t2.cos(), c * t3.cos());
        let dx =
            j.try_inverse().expect("four-bar closure Jacobian") * nalgebra::Vector2::new(r.x, r.z);
        t2 -= dx[0];
        t3 -= dx[1];
    }
    (desc, [t1, t2 - t1, t3])
}

fn rod_inertia_x(m: f64, l: f64) -> [[f64; 3]; 3] {
    let t = m * l * l / 12.0;
    diagonal_inertia(1e-5 * m, t, t)
}

/// A random tree of `n` bodies mixing every joint kind except prescribed (revolute,
/// prismatic, universal, spherical in child and in parent-frame coordinates, free, fixed),
/// with random placements and full random inertia tensors.
pub fn random_tree(n: usize, seed: u64) -> MultibodyDescription {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut bodies = Vec::with_capacity(n);
    for i in 0..n {
        let parent = if i == 0 {
            WORLD.to_string()
        } else {
            format!("b{}", rng.gen_range(0..i))
        };
        let axis = [
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        ];
        let kind = match (i, rng.gen_range(0..7)) {
            (0, _) | (_, 0) => JointKind::Free,
            (_, 1) => JointKind::Prismatic { axis },
            (_, 2) => JointKind::Universal {
                first_axis: axis,
                second_axis: [axis[1], -axis[0], 0.3],
            },
            (_, 3) => JointKind::Fixed,
            (_, 4) => JointKind::Revolute { axis },
            (_, 5) => JointKind::SphericalParentFrame,
            _ => JointKind::Spherical,
        };
        let mut quat = [0.0; 4];
        for x in quat.iter_mut() {
            *x = rng.gen_range(-1.0..1.0);
        }
        let mass = rng.gen_range(0.5..3.0);
        // Random principal moments satisfying the triangle inequality, random rotation.
        let p = [
            rng.gen_range(0.04..0.075),
            rng.gen_range(0.04..0.075),
            rng.gen_range(0.04..0.075),
        ];
        let r = super::spatial::quaternion_matrix(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        let ic = r * Matrix3::from_diagonal(&Vector3::new(p[0], p[1], p[2])) * r.transpose();
        let ic = 0.5 * (ic + ic.transpose());
        bodies.push(BodyDescription {
            name: format!("b{i}"),
            parent,
            joint: JointDescription {
                name: format!("j{i}"),
                kind,
                position_m: [
                    rng.gen_range(-0.5..0.5),
                    rng.gen_range(-0.5..0.5),
                    rng.gen_range(-0.5..0.5),
                ],
                orientation_wxyz: quat,
            },
            mass_kg: mass,
            com_m: [
                rng.gen_range(-0.2..0.2),
                rng.gen_range(-0.2..0.2),
                rng.gen_range(-0.2..0.2),
            ],
            inertia_kgm2: [
                [ic[(0, 0)], ic[(0, 1)], ic[(0, 2)]],
                [ic[(1, 0)], ic[(1, 1)], ic[(1, 2)]],
                [ic[(2, 0)], ic[(2, 1)], ic[(2, 2)]],
            ],
        });
    }
    MultibodyDescription {
        bodies,
        ..Default::default()
    }
}

/// A random state: joint coordinates uniform in `[-1.5, 1.5]`, random unit quaternions,
/// velocities uniform in `[-2, 2]`.
pub fn random_state(model: &Multibody, rng: &mut impl Rng) -> State {
    let mut q = DVector::from_fn(model.nq(), |_, _| rng.gen_range(-1.5..1.5));
    for b in model.bodies() {
        let quaternion = match b.joint {
            super::model::JointModel::Free => Some(3),
            super::model::JointModel::Spherical
            | super::model::JointModel::SphericalParentFrame => Some(0),
            _ => None,
        };
        if let Some(first) = quaternion {
            let mut n = 0.0;
            for k in first..first + 4 {
                q[b.q_offset + k] = rng.gen_range(-1.0..1.0);
                n += q[b.q_offset + k] * q[b.q_offset + k];
            }
            for k in first..first + 4 {
                q[b.q_offset + k] /= f64::sqrt(n);
            }
        }
    }
    State {
        t: 0.0,
        q,
        v: DVector::from_fn(model.nv(), |_, _| rng.gen_range(-2.0..2.0)),
    }
}

/// Gauss-Legendre nodes and weights on `[0, 1]` (Newton iteration on `P_n`).
pub fn gauss_legendre_unit(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (z * pn - pm) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = 0.5 * (1.0 - z);
        w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// A reference [`FlexibleBody`](super::FlexibleBody): a uniform Rayleigh cantilever clamped at
/// the floating frame's origin along `e1`, bending in the `e1-e2` plane with Ritz shapes
/// `v = sum_k q_k (s/L)^(k+1)`, `k = 1..n`, sections rotated by the slope `v'` about `e3`,
/// foreshortened by `s_f(s) = 1/2 int_0^s v'^2` (so the spin stiffening comes out of the
/// inertia terms), one attachment frame at the tip. Strain energy `1/2 int EI v''^2`; damping
/// `beta K`. Mass and rotary inertia are lumped on Gauss points. For tests and benchmarks;
/// the club's shaft is `crate::shaft`.
#[derive(Clone, Debug)]
pub struct ElasticCantilever {
    length_m: f64,
    n: usize,
    points_s_m: Vec<f64>,
    elements: Vec<super::flexible::MassElement>,
    stiffness: nalgebra::DMatrix<f64>,
    beta_s: f64,
    foreshortening: bool,
}

impl ElasticCantilever {
    /// A cantilever of `length_m`, mass per length `mass_per_length_kg_per_m`, section
    /// rotary inertia per length about a diameter `rotary_kgm` (polar: twice it), bending
    /// stiffness `ei_nm2`, `coordinates` bending shapes, stiffness-proportional damping
    /// `beta_s`, `gauss_points` mass elements.
    pub fn new(
        length_m: f64,
        mass_per_length_kg_per_m: f64,
        rotary_kgm: f64,
        ei_nm2: f64,
        coordinates: usize,
        beta_s: f64,
        gauss_points: usize,
    ) -> Self {
        let (x, w) = gauss_legendre_unit(gauss_points);
        let elements = w
            .iter()
            .map(|wi| super::flexible::MassElement {
                mass_kg: mass_per_length_kg_per_m * wi * length_m,
                inertia_kgm2: Matrix3::from_diagonal(&Vector3::new(
                    2.0 * rotary_kgm * wi * length_m,
                    rotary_kgm * wi * length_m,
                    rotary_kgm * wi * length_m,
                )),
            })
            .collect();
        let n = coordinates;
        // K_kl = EI k(k+1) l(l+1) / (L^3 (k+l-1)), k, l = 1..n.
        let stiffness = nalgebra::DMatrix::from_fn(n, n, |a, b| {
            let (k, l) = ((a + 1) as f64, (b + 1) as f64);
            ei_nm2 * k * (k + 1.0) * l * (l + 1.0) / (length_m.powi(3) * (k + l - 1.0))
        });
        Self {
            length_m,
            n,
            points_s_m: x.iter().map(|xi| xi * length_m).collect(),
            elements,
            stiffness,
            beta_s,
            foreshortening: true,
        }
    }
    /// The same beam without foreshortening: the linear floating-frame model that misses the
    /// geometric stiffening (Kane, Ryan and Banerjee 1987), for comparison.
    pub fn without_foreshortening(mut self) -> Self {
        self.foreshortening = false;
        self
    }
    /// The stiffness matrix `K`.
    pub fn stiffness(&self) -> &nalgebra::DMatrix<f64> {
        &self.stiffness
    }
    /// The pose of the section at `s` for coordinates `eta`.
    pub fn section_pose(&self, eta: &[super::dual::Dual2], s: f64) -> super::dual::DualPose {
        use super::dual::{Dual2, DualPose};
        let xi = s / self.length_m;
        let mut v = Dual2::default();
        let mut slope = Dual2::default();
        let mut fore = Dual2::default();
        for k in 1..=self.n {
            let kf = k as f64;
            v += eta[k - 1] * xi.powi(k as i32 + 1);
            slope += eta[k - 1] * ((kf + 1.0) * xi.powi(k as i32) / self.length_m);
            for l in (1..=self.n).filter(|_| self.foreshortening) {
                let lf = l as f64;
                // H_kl(s) = (k+1)(l+1) xi^(k+l+1) / (L (k+l+1)).
                let h = (kf + 1.0) * (lf + 1.0) * xi.powi((k + l + 1) as i32)
                    / (self.length_m * (kf + lf + 1.0));
                fore += eta[k - 1] * eta[l - 1] * (0.5 * h);
            }
        }
        let rot = DualPose::rotation_about(&[0.0, 0.0, 1.0], slope);
        DualPose::translation([Dual2::constant(s) - fore, v, Dual2::constant(0.0)]).compose(&rot)
    }
}

impl super::flexible::FlexibleBody for ElasticCantilever {
    fn coordinate_count(&self) -> usize {
        self.n
    }
    fn mass_elements(&self) -> &[super::flexible::MassElement] {
        &self.elements
    }
    fn attachment_count(&self) -> usize {
        1
    }
    fn poses(&self, eta: &[super::dual::Dual2], out: &mut [super::dual::DualPose]) {
        for (k, &s) in self.points_s_m.iter().enumerate() {
            out[k] = self.section_pose(eta, s);
        }
        out[self.points_s_m.len()] = self.section_pose(eta, self.length_m);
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
                e += 0.5 * eta[r] * self.stiffness[(r, c)] * eta[c];
            }
        }
        e
    }
}
