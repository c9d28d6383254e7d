//! Stiff and singular test problems shared by the integrator tests (`ode_implicit.rs`,
//! `ode_rosenbrock.rs`).

use golfsim::ode::OdeSystem;
use nalgebra::DMatrix;

/// Robertson's chemical kinetics (HNW II, section IV.10), optionally with its Jacobian.
pub struct Robertson {
    pub analytic: bool,
}
impl OdeSystem for Robertson {
    fn dimension(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        let a = 0.04 * y[0];
        let b = 1e4 * y[1] * y[2];
        let c = 3e7 * y[1] * y[1];
        d[0] = -a + b;
        d[1] = a - b - c;
        d[2] = c;
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) -> bool {
        if !self.analytic {
            return false;
        }
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(1, 0)] = 0.04;
        j[(1, 1)] = -1e4 * y[2] - 6e7 * y[1];
        j[(1, 2)] = -1e4 * y[1];
        j[(2, 0)] = 0.0;
        j[(2, 1)] = 6e7 * y[1];
        j[(2, 2)] = 0.0;
        true
    }
}

pub struct Blowup;
impl OdeSystem for Blowup {
    fn dimension(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[0] * y[0];
    }
}
