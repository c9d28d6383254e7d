//! Validation errors that name the field, the value and the rule.

use std::fmt;

/// One violated rule: `club.head.mass_kg = -0.2: must be > 0`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation {
    /// The field's path in the scenario (`environment.air.altitude_m`) or the option's name.
    pub path: String,
    /// The offending value as the user wrote it (or as parsed).
    pub value: String,
    /// What is allowed.
    pub rule: String,
}

impl Violation {
    /// A violation of `rule` by `path = value` (a number's long plain form shortened, as
    /// [`shown`] does).
    pub fn new(path: impl Into<String>, value: impl fmt::Display, rule: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            value: compact(value.to_string()),
            rule: rule.into(),
        }
    }
}

/// `text` itself, or in exponent form if it is a number whose plain form is longer than 20
/// characters.
fn compact(text: String) -> String {
    match text.parse::<f64>() {
        Ok(x) if text.len() > 20 => shown(x),
        _ => text,
    }
}

impl std::error::Error for Violation {}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.path, self.value, self.rule)
    }
}

/// Every problem found in one input; never empty when returned as an error.
#[derive(Clone, Debug, Default, PartialEq, Eq, thiserror::Error)]
pub struct ValidationError {
    /// The problems, in the order found.
    pub violations: Vec<Violation>,
}

impl fmt::Display for ValidationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, v) in self.violations.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{v}")?;
        }
        Ok(())
    }
}

/// A number as a violation shows it: as Rust prints it, or in exponent form where that is
/// shorter than a 20-character plain form (`1e300`, not 301 digits).
pub fn shown(value: f64) -> String {
    let plain = value.to_string();
    if plain.len() > 20 {
        format!("{value:e}")
    } else {
        plain
    }
}

/// Collects violations while a description is checked.
#[derive(Debug, Default)]
pub struct Validator {
    violations: Vec<Violation>,
}

impl Validator {
    /// An empty validator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records a violation.
    pub fn push(
        &mut self,
        path: impl Into<String>,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) {
        self.violations.push(Violation::new(path, value, rule));
    }

    /// `value` must be finite.
    pub fn finite(&mut self, path: &str, value: f64) -> bool {
        if value.is_finite() {
            true
        } else {
            self.push(path, value, "must be a finite number");
            false
        }
    }

    /// `value` must be finite and > `bound`.
    pub fn greater(&mut self, path: &str, value: f64, bound: f64) {
        if self.finite(path, value) && value <= bound {
            self.push(path, value, format!("must be > {bound}"));
        }
    }

    /// `value` must be finite and >= `bound`.
    pub fn at_least(&mut self, path: &str, value: f64, bound: f64) {
        if self.finite(path, value) && value < bound {
            self.push(path, value, format!("must be >= {bound}"));
        }
    }

    /// `value` must be finite and within `[low, high]`.
    pub fn within(&mut self, path: &str, value: f64, low: f64, high: f64) {
        if self.finite(path, value) && !(low..=high).contains(&value) {
            self.push(path, value, format!("must be within [{low}, {high}]"));
        }
    }

    /// `value` must be finite and meet the caller's own rule: `ok` (whether it does, computed
    /// from `value`), `rule` (what it says, pushed when it does not).
    pub fn satisfies(&mut self, path: &str, value: f64, ok: bool, rule: impl Into<String>) {
        if self.finite(path, value) && !ok {
            self.push(path, value, rule);
        }
    }

    /// `value` must be finite and within the open interval `(low, high)`.
    pub fn strictly_within(&mut self, path: &str, value: f64, low: f64, high: f64) {
        if self.finite(path, value) && !(value > low && value < high) {
            self.push(path, value, format!("must be within ({low}, {high})"));
        }
    }

    /// Adds violations found by another check.
    pub fn extend_violations(&mut self, violations: impl IntoIterator<Item = Violation>) {
        self.violations.extend(violations);
    }

    /// Adds every violation of another check.
    pub fn extend(&mut self, other: ValidationError) {
        self.violations.extend(other.violations);
    }

    /// True if nothing was found so far.
    pub fn is_clean(&self) -> bool {
        self.violations.is_empty()
    }

    /// `Ok(())` if clean, else every violation.
    pub fn finish(self) -> Result<(), ValidationError> {
        if self.violations.is_empty() {
            Ok(())
        } else {
            Err(ValidationError {
                violations: self.violations,
            })
        }
    }
}

impl ValidationError {
    /// One violation as an error.
    pub fn single(
        path: impl Into<String>,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) -> Self {
        let mut v = Validator::new();
        v.push(path, value, rule);
        Self {
            violations: v.violations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_path_value_and_rule() {
        let mut v = Validator::new();
        v.greater("club.head.mass_kg", -0.2, 0.0);
        v.within("ball.speed", f64::NAN, 0.0, 1.0);
        let e = v.finish().unwrap_err();
        assert_eq!(
            e.to_string(),
            "club.head.mass_kg = -0.2: must be > 0\nball.speed = NaN: must be a finite number"
        );
    }

    #[test]
    fn a_huge_or_tiny_value_is_shown_in_exponent_form_not_in_hundreds_of_digits() {
        let mut v = Validator::new();
        v.within("delivery.club_speed_mps", 1e300, 0.0, 90.0);
        v.greater("impact.solver.rtol", -1e-300, 0.0);
        v.push("drive.longest_tee_m", 1e30, "must be within (0, 0.1016]");
        let e = v.finish().unwrap_err().to_string();
        assert_eq!(
            e,
            "delivery.club_speed_mps = 1e300: must be within [0, 90]\n\
             impact.solver.rtol = -1e-300: must be > 0\n\
             drive.longest_tee_m = 1e30: must be within (0, 0.1016]"
        );
        assert_eq!(shown(0.00000001), "0.00000001");
        assert_eq!(shown(5234000000.0), "5234000000");
    }
}
