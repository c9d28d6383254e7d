//! In-place LU factorisation with partial pivoting on a preallocated `DMatrix`, and the
//! matching solve: no allocation, unlike `nalgebra::LU::new` (which takes the matrix by value
//! and allocates its permutation), because the implicit stepper refactors inside its loop.

use nalgebra::DMatrix;

/// Factorises the square matrix `m` in place into `P m = L U` (unit lower `L` below the
/// diagonal, `U` on and above it); `pivots[k]` is the row swapped with row `k` at step `k`.
/// Returns false if a pivot is zero or not finite (singular or invalid matrix).
pub(crate) fn factor(m: &mut DMatrix<f64>, pivots: &mut [usize]) -> bool {
    let n = m.nrows();
    debug_assert_eq!(m.ncols(), n);
    debug_assert_eq!(pivots.len(), n);
    let a = m.as_mut_slice();
    for k in 0..n {
        let col = k * n;
        let mut p = k;
        let mut largest = a[col + k].abs();
        for i in k + 1..n {
            let v = a[col + i].abs();
            if v > largest {
                largest = v;
                p = i;
            }
        }
        if !(largest > 0.0 && largest.is_finite()) {
            return false;
        }
        pivots[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
        }
        let inv = 1.0 / a[col + k];
        for i in k + 1..n {
            a[col + i] *= inv;
        }
        for j in k + 1..n {
            let u = a[j * n + k];
            if u != 0.0 {
                let (left, right) = a.split_at_mut(j * n);
                let lk = &left[col + k + 1..col + n];
                for (x, l) in right[k + 1..n].iter_mut().zip(lk) {
                    *x -= l * u;
                }
            }
        }
    }
    true
}

/// Solves `m x = b` in place (`b` becomes `x`) with the factors from [`factor`].
pub(crate) fn solve(m: &DMatrix<f64>, pivots: &[usize], b: &mut [f64]) {
    let n = m.nrows();
    let a = m.as_slice();
    for (k, &p) in pivots.iter().enumerate() {
        if p != k {
            b.swap(k, p);
        }
    }
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            for i in j + 1..n {
                b[i] -= a[j * n + i] * bj;
            }
        }
    }
    for j in (0..n).rev() {
        b[j] /= a[j * n + j];
        let bj = b[j];
        if bj != 0.0 {
            for i in 0..j {
                b[i] -= a[j * n + i] * bj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solve_recovers_a_known_solution_to_1e_12() {
        // A matrix that needs pivoting (zero leading entry).
        let m = DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 2.0, 1.0, -1.0, //
                3.0, 1.0, 0.0, 2.0, //
                1.0, -1.0, 4.0, 0.5, //
                2.0, 0.0, 1.0, 3.0,
            ],
        );
        let x = [1.0, -2.0, 0.5, 3.0];
        let mut b = [0.0; 4];
        for (i, bi) in b.iter_mut().enumerate() {
            *bi = (0..4).map(|j| m[(i, j)] * x[j]).sum();
        }
        let mut f = m.clone();
        let mut piv = [0usize; 4];
        assert!(factor(&mut f, &mut piv));
        solve(&f, &piv, &mut b);
        for i in 0..4 {
            assert!(
                (b[i] - x[i]).abs() < 1e-12,
                "x[{i}] = {} instead of {}",
                b[i],
                x[i]
            );
        }
        let mut singular = DMatrix::<f64>::zeros(2, 2);
        assert!(
            !factor(&mut singular, &mut [0, 0]),
            "a zero matrix must be reported singular"
        );
    }
}
