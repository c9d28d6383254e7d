//! The flexible shaft (03-club.md, 08-data.md): parameters, the default stiff driver shaft,
//! the Ritz discretisation of a Rayleigh beam and the club-builder ratings.
//!
//! Layers: [`ShaftParams`] (serde description) -> [`Shaft`] (validated, compiled section
//! properties along the shaft) -> [`ritz::RitzBeam`] (the immutable beam matrices and shape
//! integrals for one clamp position and coordinate count). Ratings: [`ratings::frequency_cpm`],
//! [`ratings::torque_rating_deg`]. See `docs/shaft.md`.
//!
//! Positions along the shaft are `x`, the distance from the butt [m]; the beam coordinate
//! `s = x - clamp` runs from the clamp towards the tip.

pub mod chain;
pub mod default_profile;
pub mod figure;
pub mod flexible;
pub mod grip_driven;
pub mod grip_kinematics;
pub mod profile;
pub mod quadrature;
pub mod ratings;
pub mod ritz;

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::error::{ValidationError, Validator};

pub use default_profile::{Laminate, PlyProperties, TaperedTube};
pub use profile::{CompiledProfile, Interpolation, Profile, SplineProfile};
pub use ratings::{frequency_cpm, torque_rating_deg, TipBody};
pub use ritz::{BeamMount, RitzBeam, ShapeBasis};

/// The largest number of Ritz coordinates per direction. Beyond about a dozen the monomial
/// (Taylor) basis becomes too ill-conditioned in f64 (its Gram matrix is Hilbert-like).
pub const MAX_COORDINATES_PER_DIRECTION: usize = 12;

/// The largest stiffness-proportional damping coefficient accepted [s]: 1 s (167 times the
/// identified 0.006 s) puts the default shaft's first mode at about 14 times critical damping
/// (`beta omega / 2`), far beyond any real shaft; the impact's solve fails near 1e30 (its
/// step size falls to rounding at the first step).
pub const MAX_DAMPING_BETA_S: f64 = 1.0;

/// A flexible shaft as the user describes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShaftParams {
    /// Shaft length from the butt to the tip [m]. Default 1.12 (44 in, 08-data.md).
    pub length_m: f64,
    /// Mean density of the laminate [kg/m^3], below 22,600 (osmium, the densest element).
    /// Default 1480 (08-data.md).
    pub density_kg_per_m3: f64,
    /// Cross-sectional (wall) area `A(x)` [m^2]; mass per length is `density * A`.
    /// Default: the tapered tube of [`TaperedTube::default`] (linear in `x`).
    pub area_m2: Profile,
    /// Second moment of area of the section about a diameter `I(x)` [m^4]: only for the
    /// Rayleigh rotary inertia (`density * I` about a diameter, `2 * density * I` about the
    /// axis, a circular section). May be zero (Euler-Bernoulli). Default: the tapered tube.
    pub area_moment_m4: Profile,
    /// Bending stiffness `EI(x)` [N m^2], before [`Self::bending_stiffness_scale`].
    /// Default: `E_x * I(x)` of the tapered tube (a cubic in `x`).
    pub bending_stiffness_nm2: Profile,
    /// Torsional stiffness `GJ(x)` [N m^2]. Default: `G_xy * 2 I(x)` of the tapered tube.
    pub torsional_stiffness_nm2: Profile,
    /// Axial stiffness `EA(x)` [N]. Default: `E_x * A(x)` of the tapered tube.
    pub axial_stiffness_n: Profile,
    /// Factor on `EI` [-], within [0.01, 100]. Default 1.0: the default profile is itself
    /// calibrated; the 1.5 of the reference work belongs to its manufacturer profile only
    /// (03-club.md).
    pub bending_stiffness_scale: f64,
    /// Stiffness-proportional damping coefficient: damping matrix `beta * K` [s], for
    /// bending, torsion and axial alike, within [0, [`MAX_DAMPING_BETA_S`]]. Default 0.006
    /// (03-club.md, identified with u0111).
    pub damping_beta_s: f64,
    /// The grip's mass, spread uniformly over the top of the shaft (no stiffness).
    pub grip: GripParams,
    /// Ritz coordinates per direction, `uABCD` (axial, bending v, bending w, torsion):
    /// `"u0111"` or `[0, 1, 1, 1]`, each at most 12 and at least one in all (none is the
    /// rigid shaft). Default `u0333`, from the convergence study in `docs/shaft.md`.
    pub coordinates: RitzCounts,
}

impl Default for ShaftParams {
    fn default() -> Self {
        TaperedTube::default().shaft_params()
    }
}

/// The grip as distributed mass over the top of the shaft.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GripParams {
    /// Grip mass [kg], at most 1; 0 leaves the grip out. Default 0.050: a standard rubber
    /// grip (08-data.md, "about 50 g"); the default models it.
    pub mass_kg: f64,
    /// Length of shaft the grip covers from the butt [m]. Default 0.270 (08-data.md; a
    /// 10.5 in grip).
    pub length_m: f64,
    /// Radius of gyration of the grip's section about the shaft axis [m], for its rotary
    /// inertia (half its square about a diameter), at most 0.05. Default 0.0097: a rubber tube of
    /// 23 mm outer and 15 mm inner diameter, `sqrt((11.5^2 + 7.5^2)/2)` mm.
    pub radius_of_gyration_m: f64,
}

impl Default for GripParams {
    fn default() -> Self {
        Self {
            mass_kg: 0.050,
            length_m: 0.270,
            radius_of_gyration_m: 0.0097,
        }
    }
}

/// Ritz coordinates per direction (`uABCD`). Serialised as `"u0111"` when every count is a
/// single digit, else as `[a, b, c, d]`; both forms are accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "RitzCountsRepr", into = "RitzCountsRepr")]
pub struct RitzCounts {
    /// Axial coordinates (`u`, shapes `x ... x^n`).
    pub axial: usize,
    /// Bending coordinates along the beam frame's second axis (`v`, shapes `x^2 ... x^(n+1)`).
    pub bending_v: usize,
    /// Bending coordinates along the third axis (`w`, shapes `x^2 ... x^(n+1)`).
    pub bending_w: usize,
    /// Torsion coordinates (`phi`, shapes `x ... x^n`).
    pub torsion: usize,
}

impl RitzCounts {
    /// The reference work's configuration `u0111`.
    pub const REFERENCE_U0111: RitzCounts = RitzCounts::new(0, 1, 1, 1);
    /// The default `u0333` (docs/shaft.md, convergence study).
    pub const DEFAULT: RitzCounts = RitzCounts::new(0, 3, 3, 3);

    /// Counts in `uABCD` order.
    pub const fn new(axial: usize, bending_v: usize, bending_w: usize, torsion: usize) -> Self {
        Self {
            axial,
            bending_v,
            bending_w,
            torsion,
        }
    }

    /// The same count in every direction except axial (`u0nnn`).
    pub const fn uniform(n: usize) -> Self {
        Self::new(0, n, n, n)
    }

    /// Total number of elastic coordinates.
    pub fn total(&self) -> usize {
        self.axial + self.bending_v + self.bending_w + self.torsion
    }

    /// The largest count of the four directions.
    pub fn largest(&self) -> usize {
        self.axial
            .max(self.bending_v)
            .max(self.bending_w)
            .max(self.torsion)
    }

    /// Parses `"u0111"` (exactly four digits after `u`) or, for counts above 9, four
    /// comma-separated counts `"[0, 12, 12, 12]"` (the brackets optional).
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        if let Some(digits) = t.strip_prefix('u') {
            if digits.len() == 4 && digits.chars().all(|c| c.is_ascii_digit()) {
                let n: Vec<usize> = digits.bytes().map(|b| (b - b'0') as usize).collect();
                return Ok(Self::new(n[0], n[1], n[2], n[3]));
            }
        } else {
            let inner = t
                .strip_prefix('[')
                .and_then(|r| r.strip_suffix(']'))
                .unwrap_or(t);
            let n: Vec<Option<usize>> = inner.split(',').map(|c| c.trim().parse().ok()).collect();
            if let [Some(a), Some(b), Some(c), Some(d)] = n[..] {
                return Ok(Self::new(a, b, c, d));
            }
        }
        Err(format!(
            "{text:?} is neither uABCD notation (\"u\" and four digits, e.g. \"u0111\") nor \
             four counts (e.g. \"[0, 12, 12, 12]\" for counts above 9)"
        ))
    }

    /// Checks the counts against [`MAX_COORDINATES_PER_DIRECTION`], and that there is at
    /// least one (a beam without coordinates is rigid: the rigid shaft model is that club).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        if self.total() == 0 {
            v.push(
                path,
                self,
                "needs at least one coordinate in some direction (a Ritz beam without \
                 coordinates is rigid: use the rigid shaft model, --shaft-model rigid)",
            );
        }
        for (name, n) in [
            ("axial", self.axial),
            ("bending_v", self.bending_v),
            ("bending_w", self.bending_w),
            ("torsion", self.torsion),
        ] {
            if n > MAX_COORDINATES_PER_DIRECTION {
                v.push(
                    format!("{path}.{name}"),
                    n,
                    format!(
                        "must be <= {MAX_COORDINATES_PER_DIRECTION} (monomial basis conditioning)"
                    ),
                );
            }
        }
    }
}

impl Default for RitzCounts {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl fmt::Display for RitzCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = [self.axial, self.bending_v, self.bending_w, self.torsion];
        if c.iter().all(|&n| n <= 9) {
            write!(f, "u{}{}{}{}", c[0], c[1], c[2], c[3])
        } else {
            write!(f, "u({},{},{},{})", c[0], c[1], c[2], c[3])
        }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum RitzCountsRepr {
    Notation(String),
    Counts([usize; 4]),
}

impl TryFrom<RitzCountsRepr> for RitzCounts {
    type Error = String;
    fn try_from(r: RitzCountsRepr) -> Result<Self, String> {
        match r {
            RitzCountsRepr::Notation(s) => RitzCounts::parse(&s),
            RitzCountsRepr::Counts(c) => Ok(RitzCounts::new(c[0], c[1], c[2], c[3])),
        }
    }
}

impl From<RitzCounts> for RitzCountsRepr {
    fn from(c: RitzCounts) -> Self {
        let a = [c.axial, c.bending_v, c.bending_w, c.torsion];
        if a.iter().all(|&n| n <= 9) {
            RitzCountsRepr::Notation(c.to_string())
        } else {
            RitzCountsRepr::Counts(a)
        }
    }
}

impl ShaftParams {
    /// Checks every field; `path` prefixes the field names (`club.shaft`).
    pub fn validate(&self, path: &str, v: &mut Validator) {
        let p = |f: &str| {
            if path.is_empty() {
                f.to_string()
            } else {
                format!("{path}.{f}")
            }
        };
        v.greater(&p("length_m"), self.length_m, 0.0);
        // Upper bounds: no material denser than osmium (22,590 kg/m^3); stiffness scaled by
        // at most a factor of 100 either way; a grip of at most 1 kg (the default's 50 g,
        // 08-data.md, twenty times over) with its mass within 50 mm of the axis.
        v.strictly_within(
            &p("density_kg_per_m3"),
            self.density_kg_per_m3,
            0.0,
            22_600.0,
        );
        v.within(
            &p("bending_stiffness_scale"),
            self.bending_stiffness_scale,
            0.01,
            100.0,
        );
        let beta = self.damping_beta_s;
        v.satisfies(
            &p("damping_beta_s"),
            beta,
            (0.0..=MAX_DAMPING_BETA_S).contains(&beta),
            format!(
                "must be within [0, {MAX_DAMPING_BETA_S}] s (the identified value is 0.006 s, \
                 about 8 % of critical on the first mode; 1 s makes it about 14 times critical)"
            ),
        );
        v.within(&p("grip.mass_kg"), self.grip.mass_kg, 0.0, 1.0);
        v.within(
            &p("grip.radius_of_gyration_m"),
            self.grip.radius_of_gyration_m,
            0.0,
            0.05,
        );
        if self.grip.mass_kg > 0.0 {
            v.greater(&p("grip.length_m"), self.grip.length_m, 0.0);
            if self.length_m.is_finite() && self.grip.length_m > self.length_m {
                v.push(
                    p("grip.length_m"),
                    self.grip.length_m,
                    format!("must be <= length_m = {}", self.length_m),
                );
            }
        }
        self.coordinates.validate(&p("coordinates"), v);
        let length = if self.length_m.is_finite() && self.length_m > 0.0 {
            self.length_m
        } else {
            return;
        };
        for (name, prof, allow_zero) in self.profiles() {
            let mut local = Validator::new();
            prof.validate(&p(name), length, &mut local);
            if local.is_clean() {
                prof.compile()
                    .check_sign(&p(name), length, allow_zero, &mut local);
            }
            if let Err(e) = local.finish() {
                v.extend(e);
            }
        }
    }

    fn profiles(&self) -> [(&'static str, &Profile, bool); 5] {
        [
            ("area_m2", &self.area_m2, false),
            ("area_moment_m4", &self.area_moment_m4, true),
            ("bending_stiffness_nm2", &self.bending_stiffness_nm2, false),
            (
                "torsional_stiffness_nm2",
                &self.torsional_stiffness_nm2,
                false,
            ),
            ("axial_stiffness_n", &self.axial_stiffness_n, false),
        ]
    }

    /// Validates and compiles.
    pub fn compile(&self) -> Result<Shaft, ValidationError> {
        let mut v = Validator::new();
        self.validate("shaft", &mut v);
        v.finish()?;
        Ok(Shaft {
            params: self.clone(),
            area: self.area_m2.compile(),
            area_moment: self.area_moment_m4.compile(),
            bending: self.bending_stiffness_nm2.compile(),
            torsion: self.torsional_stiffness_nm2.compile(),
            axial: self.axial_stiffness_n.compile(),
        })
    }
}

/// Section properties at one place along the shaft (the grip included where it lies).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Mass per length [kg/m].
    pub mass_per_length_kg_per_m: f64,
    /// Mass moment of inertia per length about a diameter [kg m] (Rayleigh rotary inertia).
    pub diametral_inertia_kg_m: f64,
    /// Mass moment of inertia per length about the shaft axis [kg m].
    pub polar_inertia_kg_m: f64,
    /// Bending stiffness, scale applied [N m^2].
    pub bending_stiffness_nm2: f64,
    /// Torsional stiffness [N m^2].
    pub torsional_stiffness_nm2: f64,
    /// Axial stiffness [N].
    pub axial_stiffness_n: f64,
}

/// A validated shaft: section properties along `x` (from the butt).
#[derive(Clone, Debug, PartialEq)]
pub struct Shaft {
    params: ShaftParams,
    area: CompiledProfile,
    area_moment: CompiledProfile,
    bending: CompiledProfile,
    torsion: CompiledProfile,
    axial: CompiledProfile,
}

impl Shaft {
    /// The description it was compiled from.
    pub fn params(&self) -> &ShaftParams {
        &self.params
    }

    /// Shaft length [m].
    pub fn length_m(&self) -> f64 {
        self.params.length_m
    }

    /// Section properties at `x` [m from the butt].
    pub fn section(&self, x: f64) -> Section {
        let rho = self.params.density_kg_per_m3;
        let g = &self.params.grip;
        let (grip_mu, grip_r2) = if g.mass_kg > 0.0 && x <= g.length_m {
            (g.mass_kg / g.length_m, g.radius_of_gyration_m.powi(2))
        } else {
            (0.0, 0.0)
        };
        let rho_i = rho * self.area_moment.eval(x);
        Section {
            mass_per_length_kg_per_m: rho * self.area.eval(x) + grip_mu,
            diametral_inertia_kg_m: rho_i + 0.5 * grip_mu * grip_r2,
            polar_inertia_kg_m: 2.0 * rho_i + grip_mu * grip_r2,
            bending_stiffness_nm2: self.params.bending_stiffness_scale * self.bending.eval(x),
            torsional_stiffness_nm2: self.torsion.eval(x),
            axial_stiffness_n: self.axial.eval(x),
        }
    }

    /// Places where a section property is not smooth (spline knots, the grip's end) inside
    /// `(a, b)`, sorted.
    pub fn breakpoints(&self, a: f64, b: f64) -> Vec<f64> {
        let mut k: Vec<f64> = [
            &self.area,
            &self.area_moment,
            &self.bending,
            &self.torsion,
            &self.axial,
        ]
        .iter()
        .flat_map(|p| p.knots().iter().copied())
        .collect();
        if self.params.grip.mass_kg > 0.0 {
            k.push(self.params.grip.length_m);
        }
        k.retain(|&x| x > a && x < b);
        k.sort_by(f64::total_cmp);
        k.dedup();
        k
    }

    /// The highest polynomial degree of any section property on a smooth piece.
    pub fn piece_degree(&self) -> usize {
        [
            &self.area,
            &self.area_moment,
            &self.bending,
            &self.torsion,
            &self.axial,
        ]
        .iter()
        .map(|p| p.piece_degree())
        .max()
        .unwrap_or(0)
    }

    /// The highest polynomial degrees on a smooth piece of the area and of the area moment
    /// (hence of the mass and of the rotary inertia per length).
    pub fn mass_piece_degrees(&self) -> (usize, usize) {
        (self.area.piece_degree(), self.area_moment.piece_degree())
    }

    /// Integrates `f(x)` over `[a, b]` by composite Gauss-Legendre, split at the
    /// breakpoints, with `points` per piece.
    pub fn integrate(&self, a: f64, b: f64, points: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (gx, gw) = quadrature::gauss_legendre(points);
        let mut edges = vec![a];
        edges.extend(self.breakpoints(a, b));
        edges.push(b);
        let mut sum = 0.0;
        for e in edges.windows(2) {
            let (mid, half) = (0.5 * (e[0] + e[1]), 0.5 * (e[1] - e[0]));
            for (x, w) in gx.iter().zip(&gw) {
                sum += w * half * f(mid + half * x);
            }
        }
        sum
    }

    /// Mass of the bare shaft, grip excluded [kg]: `int density A dx`.
    pub fn mass_kg(&self) -> f64 {
        let rho = self.params.density_kg_per_m3;
        self.integrate(0.0, self.length_m(), self.quad_points(2), |x| {
            rho * self.area.eval(x)
        })
    }

    /// Balance point of the bare shaft, distance from the butt [m]: `int rho A x / m`.
    pub fn balance_point_from_butt_m(&self) -> f64 {
        let rho = self.params.density_kg_per_m3;
        let first = self.integrate(0.0, self.length_m(), self.quad_points(3), |x| {
            rho * self.area.eval(x) * x
        });
        first / self.mass_kg()
    }

    fn quad_points(&self, extra_degree: usize) -> usize {
        (self.piece_degree() + extra_degree).div_ceil(2) + 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_round_trips_through_toml_and_json() {
        let p = ShaftParams::default();
        let t = toml::to_string(&p).unwrap();
        let back: ShaftParams = toml::from_str(&t).unwrap();
        // the TOML writer may drop a last bit of a float; the text must be a fixed point
        assert_eq!(toml::to_string(&back).unwrap(), t, "TOML round trip:\n{t}");
        assert_eq!(p.coordinates, back.coordinates);
        let j = serde_json::to_string(&p).unwrap();
        let back_j: ShaftParams = serde_json::from_str(&j).unwrap();
        // serde_json's default float parser may be off by an ulp: compare to 1e-15
        let coeffs = |q: &ShaftParams| -> Vec<f64> {
            q.profiles()
                .iter()
                .flat_map(|(_, prof, _)| match prof {
                    Profile::Polynomial(c) => c.clone(),
                    Profile::Spline(s) => s.values.clone(),
                })
                .collect()
        };
        for (a, b) in coeffs(&p).iter().zip(coeffs(&back_j).iter()) {
            assert!(
                (a - b).abs() <= 1e-15 * a.abs(),
                "JSON round trip {a} vs {b} (1e-15)"
            );
        }
        assert_eq!(
            ShaftParams {
                area_m2: p.area_m2.clone(),
                area_moment_m4: p.area_moment_m4.clone(),
                bending_stiffness_nm2: p.bending_stiffness_nm2.clone(),
                torsional_stiffness_nm2: p.torsional_stiffness_nm2.clone(),
                axial_stiffness_n: p.axial_stiffness_n.clone(),
                ..back_j
            },
            p
        );
        assert!(t.contains("coordinates = \"u0333\""), "{t}");
    }

    #[test]
    fn coordinates_accept_notation_and_arrays() {
        let a: ShaftParams = toml::from_str("coordinates = \"u0111\"").unwrap();
        assert_eq!(a.coordinates, RitzCounts::REFERENCE_U0111);
        let b: ShaftParams = toml::from_str("coordinates = [2, 10, 11, 4]").unwrap();
        assert_eq!(b.coordinates, RitzCounts::new(2, 10, 11, 4));
        assert_eq!(b.coordinates.to_string(), "u(2,10,11,4)");
        let e = toml::from_str::<ShaftParams>("coordinates = \"u011\"").unwrap_err();
        assert!(e.to_string().contains("uABCD"), "{e}");
        // The command line's forms: four counts, with or without brackets.
        for text in ["[2, 10, 11, 4]", "2,10,11,4", " [2,10, 11,4] "] {
            assert_eq!(
                RitzCounts::parse(text),
                Ok(RitzCounts::new(2, 10, 11, 4)),
                "{text}"
            );
        }
        for text in ["u01111", "[1, 2, 3]", "1,2,3,x", "u0a11", ""] {
            let e = RitzCounts::parse(text).unwrap_err();
            assert!(e.contains("four counts"), "{text}: {e}");
        }
        let e = toml::from_str::<ShaftParams>("lenght_m = 1.0").unwrap_err();
        assert!(e.to_string().contains("lenght_m"), "typo rejected: {e}");
    }

    #[test]
    fn partial_file_keeps_defaults() {
        let p: ShaftParams = toml::from_str("length_m = 1.10\n[grip]\nmass_kg = 0.0").unwrap();
        assert_eq!(p.length_m, 1.10);
        assert_eq!(p.grip.mass_kg, 0.0);
        assert_eq!(p.density_kg_per_m3, 1480.0);
    }

    #[test]
    fn default_is_valid() {
        ShaftParams::default().compile().unwrap();
    }

    #[test]
    fn validation_names_field_value_and_rule() {
        let p = ShaftParams {
            length_m: -1.0,
            damping_beta_s: f64::NAN,
            coordinates: RitzCounts::new(0, 13, 1, 1),
            ..Default::default()
        };
        let e = p.compile().unwrap_err().to_string();
        assert!(e.contains("shaft.length_m = -1: must be > 0"), "{e}");
        assert!(
            e.contains("shaft.damping_beta_s = NaN: must be a finite number"),
            "{e}"
        );
        assert!(
            e.contains("shaft.coordinates.bending_v = 13: must be <= 12"),
            "{e}"
        );
        // No coordinates at all: a rigid beam, which the rigid shaft model is.
        let p = ShaftParams {
            coordinates: RitzCounts::new(0, 0, 0, 0),
            ..Default::default()
        };
        let e = p.compile().unwrap_err().to_string();
        assert!(
            e.contains("shaft.coordinates = u0000: needs at least one coordinate"),
            "{e}"
        );
    }

    #[test]
    fn stiffness_that_vanishes_inside_the_shaft_is_rejected_with_its_position() {
        // EI = 60 - 100 x crosses zero at x = 0.6 m
        let p = ShaftParams {
            bending_stiffness_nm2: Profile::Polynomial(vec![60.0, -100.0]),
            ..Default::default()
        };
        let e = p.compile().unwrap_err().to_string();
        assert!(e.starts_with("shaft.bending_stiffness_nm2 = "), "{e}");
        assert!(
            e.contains("at x = 0.6000 m"),
            "names the x where it fails: {e}"
        );
        assert!(e.contains("must be finite and > 0"), "{e}");
        // a natural spline undershooting below zero after a step of positive points; the
        // monotone spline through the same points stays positive
        let step = |interpolation| ShaftParams {
            torsional_stiffness_nm2: Profile::Spline(SplineProfile {
                x_m: vec![0.0, 0.4, 0.5, 0.7, 1.12],
                values: vec![50.0, 50.0, 1.0, 1.0, 1.0],
                interpolation,
            }),
            ..Default::default()
        };
        let e = step(Interpolation::NaturalCubic)
            .compile()
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("shaft.torsional_stiffness_nm2 = -"), "{e}");
        step(Interpolation::Monotone).compile().unwrap();
        let p = ShaftParams {
            area_m2: Profile::Spline(SplineProfile {
                x_m: vec![0.0, 0.5, 0.4],
                values: vec![1e-5, 1e-5],
                interpolation: Interpolation::Monotone,
            }),
            ..Default::default()
        };
        let e = p.compile().unwrap_err().to_string();
        assert!(e.contains("shaft.area_m2.spline.values"), "{e}");
        assert!(
            e.contains("shaft.area_m2.spline.x_m[2] = 0.4: must be > x_m[1]"),
            "{e}"
        );
        assert!(e.contains("must be >= the shaft length 1.12 m"), "{e}");
    }
}
