//! Finite-difference Jacobians: dense (N evaluations) and, when the system declares
//! its sparsity pattern, column-grouped (one evaluation per group of structurally
//! orthogonal columns).
//!
//! A. R. Curtis, M. J. D. Powell, J. K. Reid, "On the estimation of sparse Jacobian
//! matrices", J. Inst. Math. Appl. 13 (1974) 117–119 (greedy grouping), with the
//! largest-first column ordering of T. F. Coleman, J. J. Moré, "Estimation of sparse
//! Jacobian matrices and graph coloring problems", SIAM J. Numer. Anal. 20 (1983)
//! 187–209.

use super::OdeSystem;
use nalgebra::{SMatrix, SVector};

/// Structural sparsity of ∂f/∂x: `pattern[i][j]` is true if f_i may depend on x_j.
/// Must be conservative (an entry missing here is treated as exactly zero).
pub type Sparsity<const N: usize> = [[bool; N]; N];

/// A pattern from `N` rows of `N` characters, 'x' = structural nonzero, anything
/// else = zero (e.g. the rows printed by the benchmark). Panics on a row of the
/// wrong length (a programming error in a constant).
pub fn pattern_from_rows<const N: usize>(rows: &[&str; N]) -> Sparsity<N> {
    let mut p = [[false; N]; N];
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(
            r.chars().count(),
            N,
            "pattern row {i} must have {N} columns"
        );
        for (j, c) in r.chars().enumerate() {
            p[i][j] = c == 'x';
        }
    }
    p
}

/// Relative increment sqrt(eps) of the forward differences.
fn increment(x: f64, nominal: f64) -> f64 {
    f64::EPSILON.sqrt() * x.abs().max(nominal.abs())
}

/// Dense forward differences: column j with increment sqrt(eps)·max(|x_j|, nominal_j).
/// Returns the number of rhs evaluations (N).
pub fn dense_fd<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    t: f64,
    x: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    jac: &mut SMatrix<f64, N, N>,
) -> usize {
    let nominal = sys.nominal();
    let mut xp = *x;
    let mut fp = SVector::<f64, N>::zeros();
    for j in 0..N {
        xp[j] = x[j] + increment(x[j], nominal[j]);
        let dx_exact = xp[j] - x[j];
        sys.rhs(t, &xp, &mut fp);
        for i in 0..N {
            jac[(i, j)] = (fp[i] - f0[i]) / dx_exact;
        }
        xp[j] = x[j];
    }
    N
}

/// Greedy column groups: `group[j]` = group index of column j; returns the number of
/// groups. Two columns share a group only if no row depends on both. Columns are
/// visited largest-first (most nonzeros first, ties by index). Works on row bit
/// masks, so it needs N ≤ 128 (otherwise every column is its own group).
pub fn column_groups<const N: usize>(pattern: &Sparsity<N>, group: &mut [usize; N]) -> usize {
    if N > 128 {
        for (j, g) in group.iter_mut().enumerate() {
            *g = j;
        }
        return N;
    }
    let mut col_rows = [0u128; N];
    for (i, row) in pattern.iter().enumerate() {
        for (j, &nz) in row.iter().enumerate() {
            if nz {
                col_rows[j] |= 1u128 << i;
            }
        }
    }
    // Largest-first order (stable insertion sort by descending degree).
    let mut order = [0usize; N];
    for (k, o) in order.iter_mut().enumerate() {
        *o = k;
    }
    for k in 1..N {
        let mut m = k;
        while m > 0 && col_rows[order[m]].count_ones() > col_rows[order[m - 1]].count_ones() {
            order.swap(m, m - 1);
            m -= 1;
        }
    }
    // Union of the rows touched by each group so far.
    let mut group_rows = [0u128; N];
    let mut n_groups = 0;
    for &j in &order {
        let g = (0..n_groups)
            .find(|&g| group_rows[g] & col_rows[j] == 0)
            .unwrap_or_else(|| {
                n_groups += 1;
                n_groups - 1
            });
        group_rows[g] |= col_rows[j];
        group[j] = g;
    }
    n_groups
}

/// A sparsity pattern with its column groups ([`column_groups`]), computed once for
/// repeated [`grouped_fd_with`] calls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnGroups<const N: usize> {
    /// The pattern.
    pub pattern: Sparsity<N>,
    /// Group index of each column.
    pub group: [usize; N],
    /// Number of groups.
    pub n_groups: usize,
}

impl<const N: usize> ColumnGroups<N> {
    /// The groups of `pattern`.
    pub fn new(pattern: &Sparsity<N>) -> Self {
        let mut group = [0usize; N];
        let n_groups = column_groups(pattern, &mut group);
        ColumnGroups {
            pattern: *pattern,
            group,
            n_groups,
        }
    }
}

/// Column-grouped forward differences for a declared `pattern` (entries outside it
/// are set to zero). Returns the number of rhs evaluations (the number of groups).
/// Groups the columns on every call; see [`grouped_fd_with`] for a cached grouping.
pub fn grouped_fd<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    pattern: &Sparsity<N>,
    t: f64,
    x: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    jac: &mut SMatrix<f64, N, N>,
) -> usize {
    grouped_fd_with(sys, &ColumnGroups::new(pattern), t, x, f0, jac)
}

/// [`grouped_fd`] with the column groups computed beforehand.
pub fn grouped_fd_with<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    groups: &ColumnGroups<N>,
    t: f64,
    x: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    jac: &mut SMatrix<f64, N, N>,
) -> usize {
    jac.fill(0.0);
    for g in 0..groups.n_groups {
        grouped_fd_column_group(sys, groups, g, t, x, f0, jac);
    }
    groups.n_groups
}

/// The columns of group `g` of [`grouped_fd_with`] alone (one rhs evaluation, returned):
/// overwrites the entries of the pattern in those columns and leaves every other entry
/// of `jac` as it is. The fixed-cost integrator refreshes its Jacobian this way, one
/// group per step.
pub fn grouped_fd_column_group<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    groups: &ColumnGroups<N>,
    g: usize,
    t: f64,
    x: &SVector<f64, N>,
    f0: &SVector<f64, N>,
    jac: &mut SMatrix<f64, N, N>,
) -> usize {
    let nominal = sys.nominal();
    let ColumnGroups { pattern, group, .. } = groups;
    let mut dx = [0.0f64; N];
    let mut xp = *x;
    let mut fp = SVector::<f64, N>::zeros();
    for j in 0..N {
        if group[j] == g {
            xp[j] = x[j] + increment(x[j], nominal[j]);
            dx[j] = xp[j] - x[j];
        }
    }
    sys.rhs(t, &xp, &mut fp);
    for j in 0..N {
        if group[j] == g {
            for i in 0..N {
                if pattern[i][j] {
                    jac[(i, j)] = (fp[i] - f0[i]) / dx[j];
                }
            }
        }
    }
    1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tridiagonal nonlinear system: f_i = x_{i−1} − 2x_i² + x_{i+1}.
    struct Tri;
    const M: usize = 7;
    impl OdeSystem<M> for Tri {
        fn rhs(&self, _t: f64, x: &SVector<f64, M>, d: &mut SVector<f64, M>) {
            for i in 0..M {
                let l = if i > 0 { x[i - 1] } else { 0.0 };
                let r = if i + 1 < M { x[i + 1] } else { 0.0 };
                d[i] = l - 2.0 * x[i] * x[i] + r;
            }
        }
        fn nominal(&self) -> SVector<f64, M> {
            SVector::from_element(1.0)
        }
        fn jacobian_sparsity(&self) -> Option<Sparsity<M>> {
            let mut p = [[false; M]; M];
            for (i, row) in p.iter_mut().enumerate() {
                for (j, e) in row.iter_mut().enumerate() {
                    *e = i.abs_diff(j) <= 1;
                }
            }
            Some(p)
        }
    }

    #[test]
    fn tridiagonal_needs_three_groups_and_matches_dense() {
        let sys = Tri;
        let x = SVector::<f64, M>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
        let mut f0 = SVector::zeros();
        sys.rhs(0.0, &x, &mut f0);
        let mut jd = SMatrix::<f64, M, M>::zeros();
        let mut jg = SMatrix::<f64, M, M>::zeros();
        assert_eq!(dense_fd(&sys, 0.0, &x, &f0, &mut jd), M);
        // The trait default uses the declared pattern.
        assert_eq!(sys.jacobian(0.0, &x, &f0, &mut jg), 3);
        assert!((jd - jg).amax() < 1e-6, "{jd} vs {jg}");
        // Exact: diagonal −4x_i.
        assert!((jg[(2, 2)] + 4.0 * x[2]).abs() < 1e-6);
    }

    #[test]
    fn dense_pattern_gives_one_group_per_column() {
        let p = [[true; 4]; 4];
        let mut g = [0; 4];
        assert_eq!(column_groups(&p, &mut g), 4);
        let mut d = [[false; 4]; 4];
        for (i, row) in d.iter_mut().enumerate() {
            row[i] = true;
        }
        assert_eq!(column_groups(&d, &mut g), 1);
    }

    /// The pattern of the plant's Jacobian as detected by the benchmark: the groups
    /// must be structurally orthogonal, and largest-first beats consecutive (9).
    #[test]
    fn plant_like_pattern_groups_are_orthogonal() {
        const ROWS: [&str; 15] = [
            "xxx.........x..",
            "xxx.........x..",
            "xxxxx.......x..",
            "xxxxx.......x..",
            "..xxxxx........",
            "..xxxxx........",
            "....xxxxx......",
            "....xxxxx......",
            "......xxxxx..xx",
            "......xxxxx..xx",
            "........xxxxxxx",
            "........xxxxxxx",
            "xxx.....xxx.x..",
            "x.x..........x.",
            ".............xx",
        ];
        let p = pattern_from_rows(&ROWS);
        assert!(p[0][12] && !p[0][3] && p[14][13]);
        let mut g = [0; 15];
        let n = column_groups(&p, &mut g);
        assert!(n <= 8, "{n} groups");
        for row in &p {
            for a in 0..15 {
                for b in (a + 1)..15 {
                    assert!(
                        !(row[a] && row[b] && g[a] == g[b]),
                        "columns {a}, {b} share a row"
                    );
                }
            }
        }
    }
}
