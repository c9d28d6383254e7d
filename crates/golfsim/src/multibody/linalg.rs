//! Small allocation-free dense linear algebra on preallocated nalgebra storage: the mass
//! matrix's sparse `L^T L` factorisation and its half solves, a Cholesky factorisation with
//! diagonal pivoting and a minimum-norm solve for the (possibly rank-deficient) constraint
//! matrix `J M^-1 J^T`, and a cyclic Jacobi eigen-solver for its pseudo-inverse (the
//! reference, and the path for more than three dependent rows).

use nalgebra::{DMatrix, DVector};

/// Factor the symmetric positive definite leading `n x n` block of `a` in place as `L L^T`
/// (lower triangle). Returns the index of the first non-positive pivot on failure. The dense
/// reference of [`ltl_in_place`] in the tests.
#[cfg(test)]
pub fn cholesky_in_place(a: &mut DMatrix<f64>, n: usize) -> Result<(), usize> {
    // Column-major storage: element (i, k) at i + k * ld. Work on the lower triangle.
    let ld = a.nrows();
    let data = a.as_mut_slice();
    for j in 0..n {
        let mut d = data[j + j * ld];
        for k in 0..j {
            let l = data[j + k * ld];
            d -= l * l;
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return Err(j);
        }
        let d = d.sqrt();
        data[j + j * ld] = d;
        for k in 0..j {
            let ljk = data[j + k * ld];
            if ljk != 0.0 {
                let (head, tail) = data.split_at_mut(j * ld);
                let col_k = &head[k * ld..k * ld + n];
                let col_j = &mut tail[..n];
                for i in j + 1..n {
                    col_j[i] -= col_k[i] * ljk;
                }
            }
        }
        let inv = 1.0 / d;
        for x in &mut data[j * ld + j + 1..j * ld + n] {
            *x *= inv;
        }
    }
    Ok(())
}

/// Solve `L L^T x = b` in place (`x` holds `b` on entry), with `l` from [`cholesky_in_place`].
#[cfg(test)]
pub fn cholesky_solve_in_place(l: &DMatrix<f64>, x: &mut [f64]) {
    let n = x.len();
    let ld = l.nrows();
    let data = l.as_slice();
    // Forward: L y = b, column-oriented.
    for k in 0..n {
        let xk = x[k] / data[k + k * ld];
        x[k] = xk;
        let col = &data[k * ld..k * ld + n];
        for i in k + 1..n {
            x[i] -= col[i] * xk;
        }
    }
    // Backward: L^T x = y, row i of L^T is column i of L.
    for i in (0..n).rev() {
        let col = &data[i * ld..i * ld + n];
        let mut s = x[i];
        for k in i + 1..n {
            s -= col[k] * x[k];
        }
        x[i] = s / col[i];
    }
}

/// "No parent" in a [`MassTree`] parent array.
pub const NO_PARENT: usize = usize::MAX;

/// The sparsity of a joint-space mass matrix: `parent[k]` is the velocity coordinate just
/// above `k` in the tree (`NO_PARENT` at a root), `parent[k] < k`. `M[i][j]` can be non-zero
/// only where one of `i`, `j` is an ancestor of the other (Featherstone, *Rigid Body Dynamics
/// Algorithms*, 2008, section 6.5: branch-induced sparsity). Coordinates marked constant belong
/// to a block of `M` that never changes (a free rigid body with at most rotation-invariant
/// leaves attached, see the model's constant bodies); their factor is computed once.
#[derive(Clone, Debug, PartialEq)]
pub struct MassTree {
    /// The coordinate above each coordinate.
    pub parent: Vec<usize>,
    /// The coordinates to factorise at each evaluation, in decreasing order (the others are
    /// constant).
    pub variable_desc: Vec<usize>,
    /// [`chain_root`] of each coordinate, from `parent` once (the factor's chain rows).
    chain_roots: Vec<Option<usize>>,
    /// The constant coordinates' blocks with their inverses, once
    /// [`set_constant_inverses`](Self::set_constant_inverses) has run: the full solve
    /// [`ltl_solve_in_place`] then multiplies by these instead of substituting through them.
    blocks: Vec<InverseBlock>,
}

/// The inverse `M_B^-1` of one constant block of the mass matrix: coordinates
/// `start..start + n`, a root coordinate and the rest of its tree (nothing outside couples to
/// them), column-major. A product with it replaces the two substitutions, whose cost at
/// these sizes is mostly the walk up the tree and the divisions.
#[derive(Clone, Debug, PartialEq)]
struct InverseBlock {
    start: usize,
    n: usize,
    inverse: Vec<f64>,
}

impl InverseBlock {
    /// `x <- M_B^-1 x` (`x` the block's coordinates).
    #[inline]
    fn apply(&self, x: &mut [f64]) {
        // Fixed sizes unroll: a constant block is a free body (6) with 0, 1 or 2
        // rotation-invariant leaves (3 each); more leaves take the loop.
        match self.n {
            6 => apply_fixed::<6>(&self.inverse, x),
            9 => apply_fixed::<9>(&self.inverse, x),
            12 => apply_fixed::<12>(&self.inverse, x),
            n => {
                let mut y = [0.0; MAX_INVERSE_BLOCK];
                for (col, &xj) in self.inverse.chunks_exact(n).zip(x.iter()) {
                    for (yi, a) in y.iter_mut().zip(col) {
                        *yi += a * xj;
                    }
                }
                x.copy_from_slice(&y[..n]);
            }
        }
    }
}

/// The largest constant block multiplied by its inverse (a free body with six
/// rotation-invariant leaves); a model with a larger one keeps the substitution.
const MAX_INVERSE_BLOCK: usize = 24;

/// `x <- A x` for a column-major `N x N` matrix `a`.
#[inline]
fn apply_fixed<const N: usize>(a: &[f64], x: &mut [f64]) {
    let a = &a[..N * N];
    let xb: [f64; N] = (&*x).try_into().expect("N coordinates");
    let mut y = [0.0; N];
    for j in 0..N {
        for i in 0..N {
            y[i] += a[i + j * N] * xb[j];
        }
    }
    x.copy_from_slice(&y);
}

impl MassTree {
    /// From the parent array and a flag per coordinate for the constant ones (a constant
    /// coordinate's ancestors and descendants must be constant too).
    pub fn new(parent: Vec<usize>, constant: &[bool]) -> Self {
        let variable_desc = (0..parent.len()).rev().filter(|&k| !constant[k]).collect();
        Self {
            chain_roots: chain_roots(&parent),
            parent,
            variable_desc,
            blocks: Vec::new(),
        }
    }

    /// Precompute the inverses of the constant coordinates' blocks from `l`, their factor
    /// (the constant coordinates are those not in `variable_desc`). A block is a root
    /// coordinate and the coordinates after it whose ancestors all lie in the block; if the
    /// constant coordinates do not split that way (a tree numbered out of order), or a block
    /// has more than 24 coordinates, nothing is precomputed and the solves substitute as for
    /// the others. Returns whether the blocks were set.
    pub fn set_constant_inverses(&mut self, l: &DMatrix<f64>) -> bool {
        let nv = self.parent.len();
        let mut constant = vec![true; nv];
        for &k in &self.variable_desc {
            constant[k] = false;
        }
        let mut ranges: Vec<(usize, usize)> = Vec::new();
        for k in (0..nv).filter(|&k| constant[k]) {
            let root = self.parent[k] == NO_PARENT;
            match ranges.last_mut() {
                Some((start, end)) if *end == k && !root => {
                    let mut j = self.parent[k];
                    while j != NO_PARENT {
                        if j < *start {
                            return false;
                        }
                        j = self.parent[j];
                    }
                    *end = k + 1;
                }
                _ if root => ranges.push((k, k + 1)),
                _ => return false,
            }
        }
        if ranges
            .iter()
            .any(|(start, end)| end - start > MAX_INVERSE_BLOCK)
        {
            return false;
        }
        let mut e = vec![0.0; nv];
        let mut blocks = Vec::with_capacity(ranges.len());
        for (start, end) in ranges {
            let n = end - start;
            // Column j of M_B^-1 is M^-1 e_j, by substitution on the block alone (it does
            // not couple to the rest; `l` need hold nothing else).
            let mut inverse = vec![0.0; n * n];
            for j in 0..n {
                e.fill(0.0);
                e[start + j] = 1.0;
                substitute_lt(l, &self.parent, (start..end).rev(), &mut e);
                substitute_l(l, &self.parent, start..end, &mut e);
                inverse[j * n..(j + 1) * n].copy_from_slice(&e[start..end]);
            }
            blocks.push(InverseBlock { start, n, inverse });
        }
        self.blocks = blocks;
        true
    }

    /// Whether the constant blocks' inverses are in use.
    pub fn has_constant_inverses(&self) -> bool {
        !self.blocks.is_empty()
    }
}

/// Copy the entries of the mass matrix `m` that the factorisation of the variable
/// coordinates reads into `l`, then factor them in place as `L^T L` (Featherstone 2008,
/// Table 6.3: `L[k][i]`, `i` an ancestor of `k`, in the lower triangle). The cost is the sum
/// over coordinates of their depth squared instead of `n^3 / 6`: two free bodies are two 6 x 6
/// blocks, not one 12 x 12. Entries of constant coordinates in `l` are left as they are (their
/// factor, from [`ltl_in_place`] once). Returns the first non-positive pivot on failure.
pub fn ltl_factor(m: &DMatrix<f64>, l: &mut DMatrix<f64>, tree: &MassTree) -> Result<(), usize> {
    let ld = l.nrows();
    let parent = &tree.parent;
    let src = m.as_slice();
    let h = l.as_mut_slice();
    for &k in &tree.variable_desc {
        h[k + k * ld] = src[k + k * ld];
        let mut i = parent[k];
        while i != NO_PARENT {
            h[k + i * ld] = src[k + i * ld];
            i = parent[i];
        }
    }
    ltl_factor_coordinates(h, ld, parent, &tree.chain_roots, &tree.variable_desc)
}

/// Factor `M = L^T L` in place on all coordinates of `tree` (the tests' reference).
#[cfg(test)]
pub fn ltl_in_place(a: &mut DMatrix<f64>, parent: &[usize]) -> Result<(), usize> {
    let ld = a.nrows();
    let order: Vec<usize> = (0..parent.len()).rev().collect();
    ltl_factor_coordinates(a.as_mut_slice(), ld, parent, &chain_roots(parent), &order)
}

/// The factorisation of the coordinates `order_desc`. `chain_roots[k]` ([`chain_root`], or
/// `None` to walk the tree) selects the column-wise update of [`factor_chain_row`].
fn ltl_factor_coordinates(
    h: &mut [f64],
    ld: usize,
    parent: &[usize],
    chain_roots: &[Option<usize>],
    order_desc: &[usize],
) -> Result<(), usize> {
    // Element (i, j), j an ancestor of i or i itself, at i + j * ld.
    let mut row = [0.0; MAX_CHAIN_ROW];
    for &k in order_desc {
        let d = h[k + k * ld];
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return Err(k);
        }
        let d = d.sqrt();
        h[k + k * ld] = d;
        let inv = 1.0 / d;
        if let Some(r) = chain_roots[k] {
            if factor_chain_row(h, ld, k, r, inv, &mut row) {
                continue;
            }
        } else {
            let mut i = parent[k];
            while i != NO_PARENT {
                h[k + i * ld] *= inv;
                i = parent[i];
            }
        }
        let mut i = parent[k];
        while i != NO_PARENT {
            let lki = h[k + i * ld];
            if lki != 0.0 {
                let mut j = i;
                while j != NO_PARENT {
                    h[i + j * ld] -= lki * h[k + j * ld];
                    j = parent[j];
                }
            }
            i = parent[i];
        }
    }
    Ok(())
}

/// The longest row [`factor_chain_row`] takes (longer ones walk the tree).
const MAX_CHAIN_ROW: usize = 64;

/// [`chain_root`] of every coordinate.
fn chain_roots(parent: &[usize]) -> Vec<Option<usize>> {
    (0..parent.len()).map(|k| chain_root(parent, k)).collect()
}

/// `Some(r)` if the ancestors of `k` are exactly `k - 1, k - 2, .., r` (a chain numbered
/// in order, as a multi-coordinate joint and a flexible body's coordinates are), `r < k`
/// and the row fits [`MAX_CHAIN_ROW`]; else `None`.
fn chain_root(parent: &[usize], k: usize) -> Option<usize> {
    let mut i = k;
    while parent[i] != NO_PARENT {
        if parent[i] + 1 != i {
            return None;
        }
        i = parent[i];
    }
    (i < k && k - i <= MAX_CHAIN_ROW).then_some(i)
}

/// One step of [`ltl_factor_coordinates`] for a coordinate `k` whose ancestors are the
/// chain `r..k`: row `k` is scaled by `inv` (into `row` too), then, if none of its entries
/// is zero, the update `h(i, j) -= l(k, i) l(k, j)` runs down the columns `j` of the chain
/// (contiguous in memory) instead of along the rows. Each entry gets the same product and
/// the same subtraction as in the walk up the tree, so the factor is the same to the bit.
/// Returns false (the update not done) if an entry is zero: the walk skips those rows, and
/// subtracting `0 l(k, j)` could flip the sign of a zero.
fn factor_chain_row(
    h: &mut [f64],
    ld: usize,
    k: usize,
    r: usize,
    inv: f64,
    row: &mut [f64; MAX_CHAIN_ROW],
) -> bool {
    let n = k - r;
    let row = &mut row[..n];
    let mut any_zero = false;
    for (c, x) in row.iter_mut().enumerate() {
        let e = &mut h[k + (r + c) * ld];
        *e *= inv;
        *x = *e;
        any_zero |= *e == 0.0;
    }
    if any_zero {
        return false;
    }
    for (c, &lkj) in row.iter().enumerate() {
        let j = r + c;
        // Column j, rows j..k: h(i, j) -= l(k, i) l(k, j), l(k, i) = row[i - r].
        let column = &mut h[j + j * ld..k + j * ld];
        for (x, &lki) in column.iter_mut().zip(&row[c..]) {
            *x -= lki * lkj;
        }
    }
    true
}

/// Solve `L^T L x = b` in place (`x` holds `b` on entry), with `l` from [`ltl_factor`] and
/// the same tree (Featherstone 2008, Table 6.4): [`ltl_solve_lt_in_place`] then
/// [`ltl_solve_l_in_place`].
///
/// With the constant blocks' inverses set ([`MassTree::set_constant_inverses`]) the
/// constant coordinates are multiplied by them and only the others substituted.
pub fn ltl_solve_in_place(l: &DMatrix<f64>, tree: &MassTree, x: &mut [f64]) {
    let parent = &tree.parent;
    if tree.blocks.is_empty() {
        substitute_lt(l, parent, (0..x.len()).rev(), x);
        substitute_l(l, parent, 0..x.len(), x);
        return;
    }
    substitute_lt(l, parent, tree.variable_desc.iter().copied(), x);
    substitute_l(l, parent, tree.variable_desc.iter().rev().copied(), x);
    for b in &tree.blocks {
        b.apply(&mut x[b.start..b.start + b.n]);
    }
}

/// `x <- L^-T x` (the first half of [`ltl_solve_in_place`]: `M^-1 = L^-1 L^-T`). Zero
/// entries are skipped (exactly: they change nothing), so a right-hand side that lives on
/// one branch of the tree (a loop constraint's row) only touches that branch.
pub fn ltl_solve_lt_in_place(l: &DMatrix<f64>, parent: &[usize], x: &mut [f64]) {
    substitute_lt(l, parent, (0..x.len()).rev(), x);
}

/// `x <- L^-1 x` (the second half of [`ltl_solve_in_place`]).
pub fn ltl_solve_l_in_place(l: &DMatrix<f64>, parent: &[usize], x: &mut [f64]) {
    substitute_l(l, parent, 0..x.len(), x);
}

/// `L^-T` on the coordinates `desc` (decreasing; their ancestors among them).
fn substitute_lt(
    l: &DMatrix<f64>,
    parent: &[usize],
    desc: impl Iterator<Item = usize>,
    x: &mut [f64],
) {
    let ld = l.nrows();
    let h = l.as_slice();
    for i in desc {
        if x[i] == 0.0 {
            continue;
        }
        let xi = x[i] / h[i + i * ld];
        x[i] = xi;
        let mut j = parent[i];
        while j != NO_PARENT {
            x[j] -= h[i + j * ld] * xi;
            j = parent[j];
        }
    }
}

/// `L^-1` on the coordinates `asc` (increasing; their ancestors among them).
fn substitute_l(
    l: &DMatrix<f64>,
    parent: &[usize],
    asc: impl Iterator<Item = usize>,
    x: &mut [f64],
) {
    let ld = l.nrows();
    let h = l.as_slice();
    for i in asc {
        let mut s = x[i];
        let mut j = parent[i];
        while j != NO_PARENT {
            s -= h[i + j * ld] * x[j];
            j = parent[j];
        }
        x[i] = s / h[i + i * ld];
    }
}

/// Cholesky factorisation with diagonal pivoting of the symmetric positive semidefinite
/// leading `n x n` block of `a` (overwritten): `P^T A P = L L^T` on the first `r` columns,
/// `perm[k]` the row of `A` in position `k`. Stops when every remaining diagonal entry of the
/// Schur complement is at most `floor`; returns the rank `r` so found (Golub & Van Loan,
/// *Matrix Computations*, 4th ed., 2013, Algorithm 4.2.4, outer-product form). Column `k < r`
/// holds `L` below and on the diagonal; the trailing block `r..n` holds the Schur complement
/// `A22 - L21 L21^T` (both triangles).
pub fn pivoted_cholesky_in_place(
    a: &mut DMatrix<f64>,
    n: usize,
    floor: f64,
    perm: &mut [usize],
) -> usize {
    for (k, p) in perm.iter_mut().enumerate().take(n) {
        *p = k;
    }
    for k in 0..n {
        let mut p = k;
        for j in k + 1..n {
            if a[(j, j)] > a[(p, p)] {
                p = j;
            }
        }
        let d = a[(p, p)];
        if d.is_nan() || d <= floor {
            return k;
        }
        if p != k {
            perm.swap(k, p);
            // Rows of the finished columns of L, then the trailing block's rows and columns.
            for c in 0..k {
                a.swap((k, c), (p, c));
            }
            for c in k..n {
                a.swap((k, c), (p, c));
            }
            for r in 0..n {
                if r >= k {
                    a.swap((r, k), (r, p));
                }
            }
        }
        let d = a[(k, k)].sqrt();
        a[(k, k)] = d;
        for i in k + 1..n {
            a[(i, k)] /= d;
        }
        for j in k + 1..n {
            let ljk = a[(j, k)];
            for i in j..n {
                let v = a[(i, j)] - a[(i, k)] * ljk;
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
        }
    }
    n
}

/// The minimum-norm solution `x` of the consistent system `A x = b` from the pivoted factor
/// of [`pivoted_cholesky_in_place`] of rank `r`: the basic solution on the pivoted rows
/// (`L11 L11^T x1 = b1`, `x2 = 0`) minus its component in the null space of `A`, spanned by
/// the columns of `N = [-L11^-T L21^T; I]` (in pivoted order). For `r = n` it is the
/// ordinary Cholesky solve; it equals the pseudo-inverse solution `A^+ b` whenever `b` is in
/// the range of `A` (test against [`pseudo_inverse_solve`]). `work` needs `n * (n - r + 1)`
/// entries; `n - r` up to 3.
pub fn pivoted_cholesky_min_norm_solve(
    l: &DMatrix<f64>,
    n: usize,
    r: usize,
    perm: &[usize],
    b: &[f64],
    x: &mut [f64],
    work: &mut [f64],
) {
    let (y, nullspace) = work.split_at_mut(n);
    // Basic solution in pivoted order.
    for k in 0..n {
        y[k] = if k < r { b[perm[k]] } else { 0.0 };
    }
    forward_backward(l, r, y);
    let d = n - r;
    if d > 0 {
        // Null space columns: N[:, c] = [-L11^-T L21[c, :]^T ; e_c].
        for c in 0..d {
            let col = &mut nullspace[c * n..(c + 1) * n];
            for k in 0..r {
                col[k] = l[(r + c, k)];
            }
            // L11^T z = L21[c, :]^T (backward).
            for k in (0..r).rev() {
                let mut s = col[k];
                for i in k + 1..r {
                    s -= l[(i, k)] * col[i];
                }
                col[k] = s / l[(k, k)];
            }
            for v in col[..r].iter_mut() {
                *v = -*v;
            }
            for (j, v) in col[r..].iter_mut().enumerate() {
                *v = if j == c { 1.0 } else { 0.0 };
            }
        }
        // Project out: y -= N (N^T N)^-1 N^T y, with the (d x d) Gram matrix solved densely.
        let mut gram = [[0.0f64; 3]; 3];
        let mut rhs = [0.0f64; 3];
        for i in 0..d {
            let ni = &nullspace[i * n..(i + 1) * n];
            for j in 0..d {
                let nj = &nullspace[j * n..(j + 1) * n];
                gram[i][j] = ni.iter().zip(nj).map(|(a, b)| a * b).sum();
            }
            rhs[i] = ni.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
        }
        let coef = solve_small_spd(&mut gram, &mut rhs, d);
        for c in 0..d {
            let col = &nullspace[c * n..(c + 1) * n];
            for k in 0..n {
                y[k] -= col[k] * coef[c];
            }
        }
    }
    for k in 0..n {
        x[perm[k]] = y[k];
    }
}

/// `L11 L11^T y = y` on the leading `r` entries (the factor's first `r` columns).
fn forward_backward(l: &DMatrix<f64>, r: usize, y: &mut [f64]) {
    for k in 0..r {
        let yk = y[k] / l[(k, k)];
        y[k] = yk;
        for i in k + 1..r {
            y[i] -= l[(i, k)] * yk;
        }
    }
    for k in (0..r).rev() {
        let mut s = y[k];
        for i in k + 1..r {
            s -= l[(i, k)] * y[i];
        }
        y[k] = s / l[(k, k)];
    }
}

/// Solves the symmetric positive definite `d x d` system (`d <= 3`) by Cholesky.
fn solve_small_spd(a: &mut [[f64; 3]; 3], b: &mut [f64; 3], d: usize) -> [f64; 3] {
    for j in 0..d {
        let row_j = a[j];
        let ljj = (row_j[j] - row_j[..j].iter().map(|x| x * x).sum::<f64>()).sqrt();
        a[j][j] = ljj;
        for row_i in a.iter_mut().take(d).skip(j + 1) {
            let dot: f64 = row_i[..j].iter().zip(&row_j[..j]).map(|(x, y)| x * y).sum();
            row_i[j] = (row_i[j] - dot) / ljj;
        }
    }
    for j in 0..d {
        let mut s = b[j];
        for k in 0..j {
            s -= a[j][k] * b[k];
        }
        b[j] = s / a[j][j];
    }
    for j in (0..d).rev() {
        let mut s = b[j];
        for k in j + 1..d {
            s -= a[k][j] * b[k];
        }
        b[j] = s / a[j][j];
    }
    *b
}

/// Eigen-decomposition of the symmetric leading `n x n` block of `a` by cyclic Jacobi
/// rotations: on return `values[..n]` holds the eigenvalues and the columns of `vectors` the
/// eigenvectors. `a` is overwritten.
pub fn symmetric_eigen_in_place(
    a: &mut DMatrix<f64>,
    n: usize,
    values: &mut DVector<f64>,
    vectors: &mut DMatrix<f64>,
) {
    for i in 0..n {
        for j in 0..n {
            vectors[(i, j)] = if i == j { 1.0 } else { 0.0 };
        }
    }
    let mut scale = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            scale = scale.max(a[(i, j)].abs());
        }
    }
    for _sweep in 0..60 {
        let mut off = 0.0f64;
        for i in 0..n {
            for j in i + 1..n {
                off = off.max(a[(i, j)].abs());
            }
        }
        if off <= 1e-17 * scale || off == 0.0 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[(p, q)];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (a[(q, q)] - a[(p, p)]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[(k, p)];
                    let akq = a[(k, q)];
                    a[(k, p)] = c * akp - s * akq;
                    a[(k, q)] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[(p, k)];
                    let aqk = a[(q, k)];
                    a[(p, k)] = c * apk - s * aqk;
                    a[(q, k)] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = vectors[(k, p)];
                    let vkq = vectors[(k, q)];
                    vectors[(k, p)] = c * vkp - s * vkq;
                    vectors[(k, q)] = s * vkp + c * vkq;
                }
            }
        }
    }
    for i in 0..n {
        values[i] = a[(i, i)];
    }
}

/// `x = A^+ b` from an eigen-decomposition, discarding eigenvalues below
/// `rank_tolerance * max eigenvalue`. Returns the rank used. `work` needs length >= n.
pub fn pseudo_inverse_solve(
    values: &DVector<f64>,
    vectors: &DMatrix<f64>,
    n: usize,
    rank_tolerance: f64,
    b: &[f64],
    x: &mut [f64],
    work: &mut [f64],
) -> usize {
    let mut max = 0.0f64;
    for i in 0..n {
        max = max.max(values[i]);
    }
    let threshold = rank_tolerance * max;
    let mut rank = 0;
    for j in 0..n {
        if values[j] > threshold && values[j] > 0.0 {
            rank += 1;
            let mut s = 0.0;
            for i in 0..n {
                s += vectors[(i, j)] * b[i];
            }
            work[j] = s / values[j];
        } else {
            work[j] = 0.0;
        }
    }
    for i in 0..n {
        let mut s = 0.0;
        for j in 0..n {
            s += vectors[(i, j)] * work[j];
        }
        x[i] = s;
    }
    rank
}

/// The symmetric generalised eigenproblem `K x = lambda M x` (`M` symmetric positive
/// definite, `K` symmetric) by Cholesky reduction: `M = L L^T`, the eigenpairs of
/// `L^-1 K L^-T`, `x = L^-T v`. Returns the eigenvalues in ascending order and the
/// mass-normalised `x` as columns (`x_i^T M x_j = delta_ij`); `None` if `M` is not positive
/// definite. Used for the shaft's natural modes (`shaft::ratings`) and for the stiff
/// elastic-damping modes of a flexible impact (`impact::attached`).
pub(crate) fn generalized_symmetric_eigen(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Option<(Vec<f64>, DMatrix<f64>)> {
    let n = m.nrows();
    let ms = (m + m.transpose()) * 0.5;
    let l = ms.cholesky()?.l();
    // L^-1 K L^-T by two triangular solves (no explicit inverse).
    let mut a = k.clone();
    if !l.solve_lower_triangular_mut(&mut a) {
        return None;
    }
    a.transpose_mut();
    if !l.solve_lower_triangular_mut(&mut a) {
        return None;
    }
    a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let mut shapes = DMatrix::zeros(n, n);
    let mut values = Vec::with_capacity(n);
    for (c, &i) in order.iter().enumerate() {
        values.push(eig.eigenvalues[i]);
        let mut x = eig.eigenvectors.column(i).into_owned();
        if !l.tr_solve_lower_triangular_mut(&mut x) {
            return None;
        }
        shapes.set_column(c, &x);
    }
    Some((values, shapes))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `j` is `i` or one of its ancestors.
    fn is_ancestor(parent: &[usize], i: usize, j: usize) -> bool {
        let mut k = i;
        while k != NO_PARENT {
            if k == j {
                return true;
            }
            k = parent[k];
        }
        false
    }

    /// The factorisation by the walk up the tree alone (every chain root `None`): the
    /// reference for `chain_rows_factor_to_the_bit_of_the_tree_walk`.
    fn ltl_by_the_walk(a: &mut DMatrix<f64>, parent: &[usize]) {
        let (ld, n) = (a.nrows(), parent.len());
        let order: Vec<usize> = (0..n).rev().collect();
        ltl_factor_coordinates(a.as_mut_slice(), ld, parent, &vec![None; n], &order).unwrap();
    }

    #[test]
    fn chain_rows_factor_to_the_bit_of_the_tree_walk() {
        // A free grip (6), a flexible body's 18 coordinates on it (one chain of 24, as the
        // full club), a branch of 3 off coordinate 5 and a second root with a chain of 9
        // (the ball); entries of a dense SPD matrix on the tree's pattern, with and without
        // zeros in the first rows factored (rows that the chain path hands back to the walk).
        let mut parent: Vec<usize> = (0..24)
            .map(|k: usize| k.checked_sub(1).unwrap_or(NO_PARENT))
            .collect();
        parent.extend([5, 24, 25]);
        parent.push(NO_PARENT);
        parent.extend(27..35);
        let n = parent.len();
        let ancestor = |i: usize, j: usize| is_ancestor(&parent, i, j);
        for zeros in [false, true] {
            // Symmetric entries on the pattern, diagonally dominant (so positive definite).
            let mut a = DMatrix::zeros(n, n);
            for i in 0..n {
                for j in 0..n {
                    if i == j {
                        a[(i, j)] = 2.0 + 0.4 * n as f64 + 0.01 * i as f64;
                    } else if ancestor(i, j) || ancestor(j, i) {
                        a[(i, j)] = 0.4 * (((i + j) * 7 + (i * j) % 5) % 11) as f64 / 11.0 - 0.1;
                    }
                }
            }
            if zeros {
                // In the first rows of the two chains to be factored (nothing has updated
                // them yet), so the zeros are there when their rows are reached.
                for (i, j) in [(23, 3), (3, 23), (35, 30), (30, 35)] {
                    a[(i, j)] = 0.0;
                }
            }
            let mut walk = a.clone();
            ltl_by_the_walk(&mut walk, &parent);
            let mut fast = a.clone();
            ltl_in_place(&mut fast, &parent).unwrap();
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(
                        fast[(i, j)].to_bits(),
                        walk[(i, j)].to_bits(),
                        "zeros {zeros}: ({i}, {j}) {} vs {}",
                        fast[(i, j)],
                        walk[(i, j)]
                    );
                }
            }
            // And it is a factor: L^T L = A on the pattern, 1e-12.
            let mut lower = DMatrix::zeros(n, n);
            for i in 0..n {
                for j in 0..n {
                    if i == j || ancestor(i, j) {
                        lower[(i, j)] = fast[(i, j)];
                    }
                }
            }
            let r = lower.transpose() * &lower - &a;
            assert!(r.amax() < 1e-12, "zeros {zeros}: residual {:e}", r.amax());
        }
    }

    #[test]
    fn a_chain_row_with_a_zero_goes_back_to_the_walk_and_keeps_the_sign_of_zero() {
        // A chain of 3 with M(2, 1) = 0 and M(1, 0) = -0: the walk skips row 1 at k = 2 and
        // L(1, 0) stays -0; the column update would subtract 0 L(2, 0) = -0 and make it +0.
        let parent = [NO_PARENT, 0, 1];
        let a = DMatrix::from_row_slice(3, 3, &[4.0, -0.0, -1.0, -0.0, 4.0, 0.0, -1.0, 0.0, 4.0]);
        let mut walk = a.clone();
        ltl_by_the_walk(&mut walk, &parent);
        let mut fast = a.clone();
        ltl_in_place(&mut fast, &parent).unwrap();
        assert_eq!(walk[(1, 0)].to_bits(), (-0.0f64).to_bits());
        for (x, y) in fast.iter().zip(walk.iter()) {
            assert_eq!(x.to_bits(), y.to_bits(), "{fast} vs {walk}");
        }
    }

    #[test]
    fn jacobi_eigen_reconstructs_matrix_to_1e_13_and_pseudo_inverse_handles_rank_2() {
        // A = B B^T with B 3x2: rank 2.
        let b = DMatrix::from_row_slice(3, 2, &[1.0, 2.0, -0.5, 0.3, 2.0, 1.0]);
        let a0 = &b * b.transpose();
        let mut a = a0.clone();
        let mut vals = DVector::zeros(3);
        let mut vecs = DMatrix::zeros(3, 3);
        symmetric_eigen_in_place(&mut a, 3, &mut vals, &mut vecs);
        let recon = &vecs * DMatrix::from_diagonal(&vals) * vecs.transpose();
        assert!((recon - &a0).norm() < 1e-13 * a0.norm());
        // Right-hand side in the range of A: A x = rhs must be met.
        let rhs = &a0 * DVector::from_vec(vec![0.3, -1.0, 0.7]);
        let mut x = [0.0; 3];
        let mut w = [0.0; 3];
        let rank = pseudo_inverse_solve(&vals, &vecs, 3, 1e-10, rhs.as_slice(), &mut x, &mut w);
        assert_eq!(rank, 2);
        let res = &a0 * DVector::from_column_slice(&x) - &rhs;
        assert!(res.norm() < 1e-12, "residual {}", res.norm());
    }

    #[test]
    fn pivoted_cholesky_min_norm_equals_the_pseudo_inverse_on_rank_deficient_matrices_1e_11() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for n in 1usize..=6 {
            for rank in n.saturating_sub(3).max(1)..=n {
                // A = B B^T with B n x rank, scaled rows (a spread of magnitudes).
                let b = DMatrix::from_fn(n, rank, |i, _| {
                    rng.gen_range(-1.0..1.0) * 10f64.powi(i as i32 % 3 - 1)
                });
                let a0 = &b * b.transpose();
                let rhs = &a0 * DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
                let mut f = a0.clone();
                let mut perm = vec![0; n];
                let max_diag = (0..n).map(|i| a0[(i, i)]).fold(0.0, f64::max);
                let r = pivoted_cholesky_in_place(&mut f, n, 1e-10 * max_diag, &mut perm);
                assert_eq!(r, rank, "n {n}: rank found {r}, built {rank}");
                let mut x = vec![0.0; n];
                let mut work = vec![0.0; 4 * n];
                pivoted_cholesky_min_norm_solve(&f, n, r, &perm, rhs.as_slice(), &mut x, &mut work);
                // The reference: pseudo-inverse from the Jacobi eigen-decomposition.
                let mut e = a0.clone();
                let (mut vals, mut vecs) = (DVector::zeros(n), DMatrix::zeros(n, n));
                symmetric_eigen_in_place(&mut e, n, &mut vals, &mut vecs);
                let (mut xr, mut w) = (vec![0.0; n], vec![0.0; n]);
                let rr =
                    pseudo_inverse_solve(&vals, &vecs, n, 1e-10, rhs.as_slice(), &mut xr, &mut w);
                assert_eq!(rr, rank);
                let scale = xr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let diff = x
                    .iter()
                    .zip(&xr)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                assert!(
                    diff < 1e-11 * scale.max(1.0),
                    "n {n}, rank {rank}: min-norm solution differs from A^+ b by {diff:e} (1e-11)"
                );
                let res = &a0 * DVector::from_column_slice(&x) - &rhs;
                assert!(
                    res.amax() < 1e-11 * rhs.amax().max(1.0),
                    "residual {}",
                    res.amax()
                );
            }
        }
    }

    #[test]
    fn sparse_ltl_on_a_branched_forest_solves_like_the_dense_cholesky_to_1e_13() {
        // Coordinates: 0 <- 1 <- 2 and 0 <- 3 <- 4 (two branches), 5 a second root, 6 <- 7 a
        // third tree.
        let parent = [NO_PARENT, 0, 1, 0, 3, NO_PARENT, NO_PARENT, 6];
        let n = parent.len();
        let ancestor = |i: usize, j: usize| is_ancestor(&parent, i, j);
        // A = B B^T + 6 I restricted to the branch pattern (still SPD: a tree-structured
        // mass matrix is built the same way in CRBA); fill by a symmetric formula.
        let mut a0 = DMatrix::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                if ancestor(i, j) || ancestor(j, i) {
                    a0[(i, j)] = if i == j {
                        8.0 + i as f64
                    } else {
                        0.3 + 0.1 * (i + j) as f64
                    };
                }
            }
        }
        let b = [1.0, -2.0, 0.5, 3.0, -1.5, 2.5, 0.7, -0.2];
        let mut dense = a0.clone();
        cholesky_in_place(&mut dense, n).unwrap();
        let mut x_dense = b;
        cholesky_solve_in_place(&dense, &mut x_dense);
        let mut sparse = a0.clone();
        ltl_in_place(&mut sparse, &parent).unwrap();
        let mut x = b;
        ltl_solve_in_place(
            &sparse,
            &MassTree::new(parent.to_vec(), &[false; 8]),
            &mut x,
        );
        // The per-evaluation route: coordinates 5..8 constant (factored once), the rest
        // copied from the matrix and factored.
        let mut tree = MassTree::new(
            parent.to_vec(),
            &[false, false, false, false, false, true, true, true],
        );
        assert_eq!(tree.variable_desc, vec![4, 3, 2, 1, 0]);
        let mut l = DMatrix::zeros(n, n);
        let mut once = a0.clone();
        ltl_in_place(&mut once, &parent).unwrap();
        for i in 5..n {
            for j in 5..n {
                l[(i, j)] = once[(i, j)];
            }
        }
        ltl_factor(&a0, &mut l, &tree).unwrap();
        let mut x2 = b;
        ltl_solve_in_place(&l, &tree, &mut x2);
        assert_eq!(x, x2);
        // With the constant blocks ({5} and {6, 7}) multiplied by their inverses: the same
        // solution to rounding.
        assert!(tree.set_constant_inverses(&l));
        assert!(tree.has_constant_inverses());
        assert_eq!(tree.blocks.len(), 2);
        let mut x3 = b;
        ltl_solve_in_place(&l, &tree, &mut x3);
        for i in 0..n {
            assert!((x3[i] - x[i]).abs() < 1e-15, "{i}: {} vs {}", x3[i], x[i]);
        }
        // The unrolled products (6, 9 and 12 coordinates: a free body with 0, 1, 2 leaves,
        // whose coordinates form one chain) against the substitution, 1e-14 relative.
        for n in [6usize, 9, 12] {
            let chain: Vec<usize> = (0..n)
                .map(|k: usize| k.checked_sub(1).unwrap_or(NO_PARENT))
                .collect();
            let g = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
            let a = &g * g.transpose() + DMatrix::identity(n, n) * n as f64;
            let mut l = a.clone();
            let mut tree = MassTree::new(chain.clone(), &vec![true; n]);
            ltl_in_place(&mut l, &chain).unwrap();
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let mut reference = rhs.clone();
            ltl_solve_in_place(&l, &tree, &mut reference);
            assert!(tree.set_constant_inverses(&l));
            let mut x = rhs.clone();
            ltl_solve_in_place(&l, &tree, &mut x);
            let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                assert!(
                    (x[i] - reference[i]).abs() <= 1e-14 * scale,
                    "n {n}, {i}: {} vs {}",
                    x[i],
                    reference[i]
                );
            }
        }
        // Constant coordinates whose tree is not numbered from its root: no blocks.
        let mut odd = MassTree::new(vec![NO_PARENT, NO_PARENT, 0], &[true, true, true]);
        assert!(!odd.set_constant_inverses(&DMatrix::identity(3, 3)));
        assert!(!odd.has_constant_inverses());
        // A block over the size limit: none either (a chain of 25 from one root).
        let chain: Vec<usize> = (0..25)
            .map(|k: usize| k.checked_sub(1).unwrap_or(NO_PARENT))
            .collect();
        let mut big = MassTree::new(chain, &[true; 25]);
        assert!(!big.set_constant_inverses(&DMatrix::identity(25, 25)));
        let ax = &a0 * DVector::from_column_slice(&x);
        for i in 0..n {
            assert!(
                (ax[i] - b[i]).abs() < 1e-13,
                "residual {i}: {}",
                ax[i] - b[i]
            );
            assert!(
                (x[i] - x_dense[i]).abs() < 1e-13,
                "{i}: {} vs {}",
                x[i],
                x_dense[i]
            );
        }
        // Outside the pattern nothing is written (the cross entries stay zero).
        assert_eq!(sparse[(3, 2)], 0.0);
        assert_eq!(sparse[(5, 0)], 0.0);
        assert_eq!(l[(7, 2)], 0.0);
        let mut bad = a0.clone();
        bad[(4, 4)] = -1.0;
        assert_eq!(ltl_factor(&bad, &mut l, &tree), Err(4));
    }

    #[test]
    fn cholesky_solves_spd_system_to_1e_13() {
        let a0 = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let mut l = a0.clone();
        cholesky_in_place(&mut l, 3).unwrap();
        let mut x = [1.0, 2.0, 3.0];
        cholesky_solve_in_place(&l, &mut x);
        let r = &a0 * DVector::from_column_slice(&x) - DVector::from_vec(vec![1.0, 2.0, 3.0]);
        assert!(r.norm() < 1e-13);
        let mut bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(cholesky_in_place(&mut bad, 2), Err(1));
    }
}
