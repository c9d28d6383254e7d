//! Spatial (6D) algebra in Featherstone's Plücker convention (RBDA 2008, chapter 2).
//!
//! A motion vector is `(angular, linear)`, a force vector `(moment, force)`, both expressed in
//! some frame's coordinates with the linear part (moment) taken at that frame's origin.
//! Hand-rolled with fixed-size nalgebra types so that the recursive algorithms never allocate.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion vector (velocity, acceleration, motion subspace column).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part [rad/s or rad/s^2].
    pub angular: Vector3<f64>,
    /// Linear part at the frame origin [m/s or m/s^2].
    pub linear: Vector3<f64>,
}

/// A spatial force vector (moment about the frame origin and force).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin [N m].
    pub moment: Vector3<f64>,
    /// Force [N].
    pub force: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Build from angular and linear parts.
    pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
        Self { angular, linear }
    }
    /// Spatial cross product for motions, `self x m`.
    #[inline]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }
    /// Spatial cross product for forces, `self x* f`.
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            moment: self.angular.cross(&f.moment) + self.linear.cross(&f.force),
            force: self.angular.cross(&f.force),
        }
    }
    /// Scalar product with a force (power).
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.moment) + self.linear.dot(&f.force)
    }
    /// As a 6-vector `(angular, linear)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }
    /// From a 6-vector `(angular, linear)`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            angular: Vector3::new(v[0], v[1], v[2]),
            linear: Vector3::new(v[3], v[4], v[5]),
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline]
    fn add(self, o: Motion) -> Motion {
        Motion {
            angular: self.angular + o.angular,
            linear: self.linear + o.linear,
        }
    }
}
impl std::ops::AddAssign for Motion {
    #[inline]
    fn add_assign(&mut self, o: Motion) {
        self.angular += o.angular;
        self.linear += o.linear;
    }
}
impl std::ops::Sub for Motion {
    type Output = Motion;
    #[inline]
    fn sub(self, o: Motion) -> Motion {
        Motion {
            angular: self.angular - o.angular,
            linear: self.linear - o.linear,
        }
    }
}
impl std::ops::Mul<f64> for Motion {
    type Output = Motion;
    #[inline]
    fn mul(self, s: f64) -> Motion {
        Motion {
            angular: self.angular * s,
            linear: self.linear * s,
        }
    }
}

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Build from moment and force.
    pub fn new(moment: Vector3<f64>, force: Vector3<f64>) -> Self {
        Self { moment, force }
    }
    /// As a 6-vector `(moment, force)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.moment.x,
            self.moment.y,
            self.moment.z,
            self.force.x,
            self.force.y,
            self.force.z,
        )
    }
    /// From a 6-vector `(moment, force)`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            moment: Vector3::new(v[0], v[1], v[2]),
            force: Vector3::new(v[3], v[4], v[5]),
        }
    }
    /// A pure force `f` acting at point `p` (both in the frame's coordinates).
    pub fn at_point(p: &Vector3<f64>, f: &Vector3<f64>) -> Self {
        Self {
            moment: p.cross(f),
            force: *f,
        }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline]
    fn add(self, o: Force) -> Force {
        Force {
            moment: self.moment + o.moment,
            force: self.force + o.force,
        }
    }
}
impl std::ops::AddAssign for Force {
    #[inline]
    fn add_assign(&mut self, o: Force) {
        self.moment += o.moment;
        self.force += o.force;
    }
}
impl std::ops::SubAssign for Force {
    #[inline]
    fn sub_assign(&mut self, o: Force) {
        self.moment -= o.moment;
        self.force -= o.force;
    }
}
impl std::ops::Sub for Force {
    type Output = Force;
    #[inline]
    fn sub(self, o: Force) -> Force {
        Force {
            moment: self.moment - o.moment,
            force: self.force - o.force,
        }
    }
}
impl std::ops::Mul<f64> for Force {
    type Output = Force;
    #[inline]
    fn mul(self, s: f64) -> Force {
        Force {
            moment: self.moment * s,
            force: self.force * s,
        }
    }
}
impl std::ops::Neg for Force {
    type Output = Force;
    #[inline]
    fn neg(self) -> Force {
        Force {
            moment: -self.moment,
            force: -self.force,
        }
    }
}

/// A Plücker coordinate transform `B_X_A` from frame A to frame B.
///
/// `rotation` is `E = R_BA` (maps A coordinates to B coordinates) and `translation` is `r`,
/// the position of B's origin relative to A's origin in A coordinates. Equivalently, the pose of
/// frame B in frame A is `(R_AB = E^T, p_AB = r)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// `E = R_BA`.
    pub rotation: Matrix3<f64>,
    /// `r = p_AB` in A coordinates [m].
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity transform.
    pub fn identity() -> Self {
        Self {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }
    /// The transform into a frame B whose pose in A is `(R_AB, p_AB)`.
    pub fn from_pose(r_ab: &Matrix3<f64>, p_ab: &Vector3<f64>) -> Self {
        Self {
            rotation: r_ab.transpose(),
            translation: *p_ab,
        }
    }
    /// Orientation of B in A, `R_AB`.
    pub fn pose_rotation(&self) -> Matrix3<f64> {
        self.rotation.transpose()
    }
    /// Apply to a motion vector: A coordinates to B coordinates.
    #[inline]
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.rotation * m.angular,
            linear: self.rotation * (m.linear - self.translation.cross(&m.angular)),
        }
    }
    /// Apply to a force vector: A coordinates to B coordinates (`X*`).
    #[inline]
    pub fn apply_force(&self, f: &Force) -> Force {
        Force {
            moment: self.rotation * (f.moment - self.translation.cross(&f.force)),
            force: self.rotation * f.force,
        }
    }
    /// Inverse applied to a motion: B coordinates to A coordinates.
    #[inline]
    pub fn inverse_apply_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation.tr_mul(&m.angular);
        Motion {
            angular: w,
            linear: self.rotation.tr_mul(&m.linear) + self.translation.cross(&w),
        }
    }
    /// Inverse applied to a force (`X^T f`): B coordinates to A coordinates.
    #[inline]
    pub fn inverse_apply_force(&self, f: &Force) -> Force {
        let force = self.rotation.tr_mul(&f.force);
        Force {
            moment: self.rotation.tr_mul(&f.moment) + self.translation.cross(&force),
            force,
        }
    }
    /// Composition: if `self = C_X_B` and `inner = B_X_A`, returns `C_X_A`.
    #[inline]
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * inner.rotation,
            translation: inner.translation + inner.rotation.tr_mul(&self.translation),
        }
    }
    /// The inverse transform `A_X_B`.
    pub fn inverse(&self) -> Transform {
        Transform {
            rotation: self.rotation.transpose(),
            translation: -(self.rotation * self.translation),
        }
    }
    /// Express a point given in B coordinates in A coordinates.
    #[inline]
    pub fn point_to_parent(&self, p_b: &Vector3<f64>) -> Vector3<f64> {
        self.translation + self.rotation.tr_mul(p_b)
    }
    /// The 6x6 motion transform matrix.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let e = self.rotation;
        let rx = skew(&self.translation);
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-e * rx));
        x
    }
}

/// The skew-symmetric cross-product matrix `[v x]`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `(sin x, cos x)` by their Taylor polynomials (through `x^17` and `x^18`, truncation
/// below 1e-19; through `x^9` and `x^8` for `|x| <= 1/16`) for `|x| <= pi/4`, else
/// [`f64::sin_cos`]: within 1 ulp of the library
/// (test `small_angle_sin_cos_is_within_2_ulp_of_the_library`), about a fifth of its cost
/// for the small rotations of a beam's sections, evaluated tens of times per right-hand
/// side.
#[inline]
pub fn sin_cos_small(x: f64) -> (f64, f64) {
    if x.abs() > std::f64::consts::FRAC_PI_4 {
        return x.sin_cos();
    }
    // sin x = x + x^3 S(x^2), cos x = 1 + x^2 C(x^2), coefficients (-1)^k / (2k+1)! and
    // (-1)^k / (2k)!, lowest first.
    const S: [f64; 8] = [
        -1.0 / 6.0,
        1.0 / 120.0,
        -1.0 / 5040.0,
        1.0 / 362_880.0,
        -1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    const C: [f64; 9] = [
        -0.5,
        1.0 / 24.0,
        -1.0 / 720.0,
        1.0 / 40_320.0,
        -1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
        -1.0 / 6_402_373_705_728_000.0,
    ];
    let x2 = x * x;
    let horner = |c: &[f64]| c.iter().rev().fold(0.0, |acc, &ck| acc * x2 + ck);
    // Below 1/16 (a beam section's slopes and twist, nearly always) through `x^9` and
    // `x^8` suffice: the first terms left out, `x^11 / 11!` and `x^10 / 10!`, are below
    // 3e-20 of the value.
    if x2 <= SMALL_X2 {
        return (x + x * x2 * horner(&S[..4]), 1.0 + x2 * horner(&C[..4]));
    }
    (x + x * x2 * horner(&S), 1.0 + x2 * horner(&C))
}

/// `(1/16)^2`: where [`sin_cos_small`] switches to its short polynomials.
const SMALL_X2: f64 = 1.0 / 256.0;

/// Rotation matrix `R(axis, angle)` (Rodrigues) for a unit `axis`.
#[inline]
pub fn axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// Rotation matrix of a (not necessarily normalised) quaternion `(w, x, y, z)`.
///
/// The quadratic form scaled by `s = 2 / |q|^2` (Shoemake's), the rotation of `q / |q|`
/// without normalising `q`: one division, no square root. The square root and the four
/// divisions of normalising first were a serial chain of about 40 cycles on every joint
/// quaternion of every right-hand side. Within 6 ulp of nalgebra's route (normalise, then
/// `to_rotation_matrix`; 4 ulp measured) and about as orthonormal (6.5 ulp against its 6), test
/// `quaternion_matrix_is_the_normalised_rotation_to_6_ulp`.
#[inline]
pub fn quaternion_matrix(w: f64, x: f64, y: f64, z: f64) -> Matrix3<f64> {
    let s = 2.0 / (w * w + x * x + y * y + z * z);
    let (xs, ys, zs) = (x * s, y * s, z * s);
    let (wx, wy, wz) = (w * xs, w * ys, w * zs);
    let (xx, xy, xz) = (x * xs, x * ys, x * zs);
    let (yy, yz, zz) = (y * ys, y * zs, z * zs);
    Matrix3::new(
        1.0 - (yy + zz),
        xy - wz,
        xz + wy,
        xy + wz,
        1.0 - (xx + zz),
        yz - wx,
        xz - wy,
        yz + wx,
        1.0 - (xx + yy),
    )
}

/// A rigid-body spatial inertia about a frame's origin: mass, first moment `h = m c` and the
/// rotational inertia `I_o` about the origin (all in that frame's coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass [kg].
    pub mass: f64,
    /// First moment of mass `m c` [kg m].
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin [kg m^2].
    pub rotational: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// Zero inertia.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }
    /// From mass, centre of mass `c` and inertia `I_c` about the centre of mass.
    /// The parallel-axis term `m (|c|^2 1 - c c^T)` is written out entry by entry, in the
    /// order of the matrix expression (the same numbers, without its temporaries; the
    /// flexible bodies call this for every mass element).
    #[inline]
    pub fn from_com(mass: f64, com: &Vector3<f64>, inertia_about_com: &Matrix3<f64>) -> Self {
        let d = com.dot(com);
        let mut rotational = *inertia_about_com;
        for j in 0..3 {
            for i in 0..3 {
                let diagonal = if i == j { d } else { 0.0 };
                rotational[(i, j)] += mass * (diagonal - com[i] * com[j]);
            }
        }
        Self {
            mass,
            first_moment: com * mass,
            rotational,
        }
    }
    /// `I v`: the momentum of a body moving with `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Motion) -> Force {
        Force {
            moment: self.rotational * v.angular + self.first_moment.cross(&v.linear),
            force: v.linear * self.mass - self.first_moment.cross(&v.angular),
        }
    }
    /// Express an inertia given in frame B in frame A, where `x = B_X_A`: `X^T I X`.
    #[inline]
    pub fn transform_to_parent(&self, x: &Transform) -> Inertia {
        let r = x.translation;
        let h = x.rotation.tr_mul(&self.first_moment);
        let i_rot = x.rotation.transpose() * self.rotational * x.rotation;
        let hr = h.dot(&r);
        let rotational = i_rot + Matrix3::identity() * (2.0 * hr + self.mass * r.dot(&r))
            - h * r.transpose()
            - r * h.transpose()
            - r * r.transpose() * self.mass;
        Inertia {
            mass: self.mass,
            first_moment: h + r * self.mass,
            rotational,
        }
    }
    /// The 6x6 matrix form.
    pub fn matrix(&self) -> Matrix6<f64> {
        let hx = skew(&self.first_moment);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_matrix_is_the_normalised_rotation_to_6_ulp() {
        // Reference: normalise, then nalgebra's rotation matrix. Each route forms an entry
        // (at most 1) with up to five roundings, within 3 ulp of 1 of the exact rotation, so
        // the two may differ by 6 ulp. Orthonormality: this route's `R R^T - 1` within 2 ulp
        // of the worst of nalgebra's on the same quaternions. Small rotations (a vector
        // part of 1e-4), near half turns (`w` of 1e-6) and general ones, both signs, scaled
        // by 0.5 to 3 (norms from near 0 to about 6).
        let mut worst = (0.0_f64, 0.0_f64, 0.0_f64);
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for i in 0..20_000 {
            let mut q = [0.0; 4];
            for c in &mut q {
                *c = rng.gen_range(-1.0..1.0);
            }
            // Near the identity and near half turns too.
            if i % 3 == 0 {
                q[0] = 1.0 + 1e-3 * q[0];
                for c in &mut q[1..] {
                    *c *= 1e-4;
                }
            } else if i % 3 == 1 {
                q[0] *= 1e-6;
            }
            let scale = [1.0, 1.0 + 1e-9, 0.5, 3.0][i % 4];
            let [w, x, y, z] = q.map(|c| c * scale);
            let r = quaternion_matrix(w, x, y, z);
            let reference =
                nalgebra::UnitQuaternion::new_normalize(nalgebra::Quaternion::new(w, x, y, z))
                    .to_rotation_matrix()
                    .into_inner();
            worst.0 = worst.0.max((r - reference).amax() / f64::EPSILON);
            worst.1 = worst
                .1
                .max((r * r.transpose() - Matrix3::identity()).amax() / f64::EPSILON);
            worst.2 = worst.2.max(
                (reference * reference.transpose() - Matrix3::identity()).amax() / f64::EPSILON,
            );
        }
        eprintln!(
            "quaternion_matrix: {} ulp from nalgebra's route, orthonormal to {} ulp \
             (nalgebra's {})",
            worst.0, worst.1, worst.2
        );
        assert!(
            worst.0 <= 6.0,
            "{} ulp from nalgebra's route (limit 6)",
            worst.0
        );
        assert!(
            worst.1 <= worst.2 + 2.0,
            "orthonormal to {} ulp, nalgebra's route to {} (limit: 2 more)",
            worst.1,
            worst.2
        );
        assert_eq!(quaternion_matrix(-2.0, 0.0, 0.0, 0.0), Matrix3::identity());
    }

    #[test]
    fn small_angle_sin_cos_is_within_2_ulp_of_the_library() {
        let ulp = |y: f64| f64::EPSILON * y.abs().max(f64::MIN_POSITIVE);
        let mut worst = (0.0_f64, 0.0_f64);
        for i in -20_000..=20_000 {
            // Across and beyond the polynomial's range, plus tiny angles.
            let x = i as f64 * 1.0e-4 + if i % 7 == 0 { 1e-9 } else { 0.0 };
            let (s, c) = sin_cos_small(x);
            let (s0, c0) = x.sin_cos();
            worst.0 = worst.0.max((s - s0).abs() / ulp(s0));
            worst.1 = worst.1.max((c - c0).abs() / ulp(c0));
        }
        // Densely around the switch to the short polynomials at 1/16.
        for i in -2_000..=2_000 {
            let x = 0.0625 * (1.0 + i as f64 * 1e-5);
            for x in [x, -x] {
                let (s, c) = sin_cos_small(x);
                let (s0, c0) = x.sin_cos();
                worst.0 = worst.0.max((s - s0).abs() / ulp(s0));
                worst.1 = worst.1.max((c - c0).abs() / ulp(c0));
            }
        }
        for x in [1e-300, -1e-20, 1e-8, std::f64::consts::FRAC_PI_4] {
            let (s, c) = sin_cos_small(x);
            worst.0 = worst.0.max((s - x.sin()).abs() / ulp(x.sin()));
            worst.1 = worst.1.max((c - x.cos()).abs() / ulp(x.cos()));
        }
        eprintln!("sin_cos_small: sin {} ulp, cos {} ulp", worst.0, worst.1);
        assert!(
            worst.0 <= 2.0 && worst.1 <= 2.0,
            "sin {} ulp, cos {} ulp (limit 2)",
            worst.0,
            worst.1
        );
    }

    fn sample_transform() -> Transform {
        let r = axis_angle(&Vector3::new(1.0, 2.0, 3.0).normalize(), 0.7);
        Transform::from_pose(&r, &Vector3::new(0.3, -0.2, 0.5))
    }

    #[test]
    fn transforms_match_their_6x6_matrices_to_1e_14() {
        let x = sample_transform();
        let m = Motion::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(-1.0, 0.5, 2.0));
        let a = x.apply_motion(&m).to_vector();
        let b = x.motion_matrix() * m.to_vector();
        assert!((a - b).norm() < 1e-14, "X m vs matrix: {}", (a - b).norm());
        let back = x.inverse_apply_motion(&x.apply_motion(&m));
        assert!((back.to_vector() - m.to_vector()).norm() < 1e-14);
        let f = Force::new(Vector3::new(0.4, -0.1, 0.2), Vector3::new(3.0, 1.0, -2.0));
        // Force transform is the inverse transpose of the motion transform.
        let xf = x.apply_force(&f).to_vector();
        let xm_inv_t = x.motion_matrix().try_inverse().unwrap().transpose();
        assert!((xf - xm_inv_t * f.to_vector()).norm() < 1e-13);
        // Power is invariant.
        assert!((x.apply_motion(&m).dot(&x.apply_force(&f)) - m.dot(&f)).abs() < 1e-13);
        let xi = x.inverse();
        let id = x.compose(&xi);
        assert!((id.rotation - Matrix3::identity()).norm() < 1e-14);
        assert!(id.translation.norm() < 1e-14);
    }

    #[test]
    fn inertia_transform_equals_x_transpose_i_x_to_1e_13() {
        let x = sample_transform();
        let i = Inertia::from_com(
            2.0,
            &Vector3::new(0.1, 0.2, -0.3),
            &Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.25),
        );
        let a = i.transform_to_parent(&x).matrix();
        let xm = x.motion_matrix();
        let b = xm.transpose() * i.matrix() * xm;
        assert!((a - b).norm() < 1e-13, "difference {}", (a - b).norm());
        let v = Motion::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(-1.0, 0.5, 2.0));
        let f = i.mul_motion(&v).to_vector();
        assert!((f - i.matrix() * v.to_vector()).norm() < 1e-14);
    }
}
