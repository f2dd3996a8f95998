//! Dense LU factorisation with partial pivoting on the stack, for the iteration
//! matrices of the implicit methods (Golub & Van Loan, "Matrix Computations",
//! Algorithm 3.4.1, Gaussian elimination with partial pivoting).
//!
//! Written out here (instead of `nalgebra::LU`) so that it is generic over `N`
//! with no trait-bound gymnastics and is guaranteed free of heap allocation.

use nalgebra::{SMatrix, SVector};

/// LU factors of an `N`×`N` matrix: `P·A = L·U`, `L` unit lower triangular (stored
/// below the diagonal), `U` upper triangular (on and above the diagonal).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    /// Row `k` of the factors came from row `perm[k]` of `A` (applied as swaps).
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorise `a`. Returns `None` if a pivot is zero or non-finite (singular or
    /// non-finite matrix).
    pub(crate) fn new(mut a: SMatrix<f64, N, N>) -> Option<Lu<N>> {
        let mut perm = [0usize; N];
        for k in 0..N {
            // Pivot search in column k.
            let mut p = k;
            let mut pmax = a[(k, k)].abs();
            for i in (k + 1)..N {
                let v = a[(i, k)].abs();
                if v > pmax {
                    pmax = v;
                    p = i;
                }
            }
            if pmax == 0.0 || !pmax.is_finite() {
                return None;
            }
            perm[k] = p;
            if p != k {
                a.swap_rows(p, k);
            }
            let pivot = a[(k, k)];
            for i in (k + 1)..N {
                let l = a[(i, k)] / pivot;
                a[(i, k)] = l;
                if l != 0.0 {
                    for j in (k + 1)..N {
                        a[(i, j)] -= l * a[(k, j)];
                    }
                }
            }
        }
        Some(Lu { lu: a, perm })
    }

    /// Solve `A·y = b` in place (`b` is overwritten with `y`).
    pub(crate) fn solve_mut(&self, b: &mut SVector<f64, N>) {
        for k in 0..N {
            b.swap_rows(k, self.perm[k]);
        }
        // Forward substitution with unit L.
        for i in 0..N {
            let mut s = b[i];
            for j in 0..i {
                s -= self.lu[(i, j)] * b[j];
            }
            b[i] = s;
        }
        // Back substitution with U.
        for i in (0..N).rev() {
            let mut s = b[i];
            for j in (i + 1)..N {
                s -= self.lu[(i, j)] * b[j];
            }
            b[i] = s / self.lu[(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_a_pivoting_system() {
        // a(0,0) = 0 forces a row swap.
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 4.0);
        let x = Vector3::new(1.0, -2.0, 0.5);
        let mut b = a * x;
        Lu::new(a).expect("regular").solve_mut(&mut b);
        assert!((b - x).norm() < 1e-14, "{b:?}");
    }

    #[test]
    fn detects_singular() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(Lu::new(a).is_none());
    }
}
