//! The number type of the right-hand side: `f64` for simulation, [`Dual`] for exact
//! directional derivatives (forward-mode automatic differentiation).
//!
//! The plant's equations are written once, generic over [`Scalar`]; the `f64`
//! instantiation calls the same `f64` operations as before (every method below is an
//! inlined delegation), so simulation is as fast as with plain `f64` code. A [`Dual`]
//! a + b·ε (ε² = 0) carries the derivative along one direction: evaluating the RHS at
//! x + ε·v, u + ε·w gives f(x, u) + ε·(∂f/∂x·v + ∂f/∂u·w) to rounding error.
//!
//! At a kink (max, min, clamp) a dual takes the derivative of the branch that the
//! value selects (the left branch at a tie), which is the one-sided derivative the
//! integrator sees.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A real number of the RHS: `f64` or [`Dual`]. Parameters stay `f64`; an operation
/// with an `f64` operand is written with the scalar on the left (`x * 2.0`).
pub trait Scalar:
    Copy
    + Debug
    + Default
    + PartialEq
    + PartialOrd
    + PartialEq<f64>
    + PartialOrd<f64>
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + nalgebra::Scalar
{
    /// A constant (zero derivative).
    fn cst(v: f64) -> Self;
    /// The value (without derivative).
    fn re(self) -> f64;
    /// max(self, v), as `f64::max`.
    fn max(self, v: f64) -> Self;
    /// min(self, v), as `f64::min`.
    fn min(self, v: f64) -> Self;
    /// self limited to [lo, hi], as `f64::clamp`.
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// √self.
    fn sqrt(self) -> Self;
    /// ln self.
    fn ln(self) -> Self;
    /// e^self.
    fn exp(self) -> Self;
    /// self^n for a constant n.
    fn powf(self, n: f64) -> Self;
    /// arccos self.
    fn acos(self) -> Self;
    /// |self|.
    fn abs(self) -> Self;
    /// The sign of the value, as `f64::signum` (a constant).
    fn signum(self) -> f64;
}

impl Scalar for f64 {
    #[inline(always)]
    fn cst(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn re(self) -> f64 {
        self
    }
    #[inline(always)]
    fn max(self, v: f64) -> f64 {
        f64::max(self, v)
    }
    #[inline(always)]
    fn min(self, v: f64) -> f64 {
        f64::min(self, v)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> f64 {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn ln(self) -> f64 {
        f64::ln(self)
    }
    #[inline(always)]
    fn exp(self) -> f64 {
        f64::exp(self)
    }
    #[inline(always)]
    fn powf(self, n: f64) -> f64 {
        f64::powf(self, n)
    }
    #[inline(always)]
    fn acos(self) -> f64 {
        f64::acos(self)
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn signum(self) -> f64 {
        f64::signum(self)
    }
}

/// A dual number re + eps·ε with ε² = 0: the value and the derivative along one
/// direction (the directional derivatives of the FMU).
pub type Dual = DualN<1>;

impl Dual {
    /// re + eps·ε.
    pub const fn one(re: f64, eps: f64) -> Dual {
        DualN::new(re, [eps])
    }
}

/// A dual number with `K` directions, re + Σ_k eps_k·ε_k (ε_k·ε_l = 0): the value and
/// its derivatives along K directions at once, so that one evaluation of the RHS gives
/// K directional derivatives (the transcendental functions are evaluated once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualN<const K: usize> {
    /// The value.
    pub re: f64,
    /// The directional derivatives.
    pub eps: [f64; K],
}

impl<const K: usize> Default for DualN<K> {
    fn default() -> Self {
        DualN::new(0.0, [0.0; K])
    }
}

impl<const K: usize> DualN<K> {
    /// re + Σ eps_k·ε_k.
    pub const fn new(re: f64, eps: [f64; K]) -> Self {
        DualN { re, eps }
    }
    /// Lane-wise combination a·self.eps + b·o.eps.
    #[inline(always)]
    fn lin(self, a: f64, o: Self, b: f64) -> [f64; K] {
        std::array::from_fn(|k| a * self.eps[k] + b * o.eps[k])
    }
    /// Lane-wise scaling of the derivatives.
    #[inline(always)]
    fn scaled(self, a: f64) -> [f64; K] {
        self.eps.map(|e| a * e)
    }
    /// f(re) with f'(re) = `slope` (chain rule); a zero lane stays exactly zero.
    #[inline]
    fn chain(self, value: f64, slope: f64) -> Self {
        DualN::new(
            value,
            self.eps.map(|e| if e == 0.0 { 0.0 } else { slope * e }),
        )
    }
}

impl<const K: usize> PartialEq<f64> for DualN<K> {
    fn eq(&self, o: &f64) -> bool {
        self.re == *o
    }
}

impl<const K: usize> PartialOrd for DualN<K> {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&o.re)
    }
}

impl<const K: usize> PartialOrd<f64> for DualN<K> {
    fn partial_cmp(&self, o: &f64) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(o)
    }
}

impl<const K: usize> Add for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        DualN::new(
            self.re + o.re,
            std::array::from_fn(|k| self.eps[k] + o.eps[k]),
        )
    }
}

impl<const K: usize> Sub for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        DualN::new(
            self.re - o.re,
            std::array::from_fn(|k| self.eps[k] - o.eps[k]),
        )
    }
}

impl<const K: usize> Mul for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        DualN::new(self.re * o.re, self.lin(o.re, o, self.re))
    }
}

impl<const K: usize> Div for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let q = self.re / o.re;
        let r = 1.0 / o.re;
        DualN::new(q, self.lin(r, o, -q * r))
    }
}

impl<const K: usize> Neg for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        DualN::new(-self.re, self.eps.map(|e| -e))
    }
}

impl<const K: usize> Add<f64> for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: f64) -> Self {
        DualN::new(self.re + o, self.eps)
    }
}

impl<const K: usize> Sub<f64> for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: f64) -> Self {
        DualN::new(self.re - o, self.eps)
    }
}

impl<const K: usize> Mul<f64> for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: f64) -> Self {
        DualN::new(self.re * o, self.scaled(o))
    }
}

impl<const K: usize> Div<f64> for DualN<K> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: f64) -> Self {
        DualN::new(self.re / o, self.eps.map(|e| e / o))
    }
}

impl<const K: usize> AddAssign for DualN<K> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl<const K: usize> Scalar for DualN<K> {
    fn cst(v: f64) -> Self {
        DualN::new(v, [0.0; K])
    }
    fn re(self) -> f64 {
        self.re
    }
    fn max(self, v: f64) -> Self {
        if self.re >= v || v.is_nan() {
            self
        } else {
            Self::cst(v)
        }
    }
    fn min(self, v: f64) -> Self {
        if self.re <= v || v.is_nan() {
            self
        } else {
            Self::cst(v)
        }
    }
    fn clamp(self, lo: f64, hi: f64) -> Self {
        if self.re < lo {
            Self::cst(lo)
        } else if self.re > hi {
            Self::cst(hi)
        } else {
            self
        }
    }
    fn sqrt(self) -> Self {
        let r = self.re.sqrt();
        self.chain(r, 0.5 / r)
    }
    fn ln(self) -> Self {
        self.chain(self.re.ln(), 1.0 / self.re)
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        self.chain(e, e)
    }
    fn powf(self, n: f64) -> Self {
        self.chain(self.re.powf(n), n * self.re.powf(n - 1.0))
    }
    fn acos(self) -> Self {
        self.chain(self.re.acos(), -1.0 / (1.0 - self.re * self.re).sqrt())
    }
    fn abs(self) -> Self {
        if self.re < 0.0 {
            -self
        } else {
            self
        }
    }
    fn signum(self) -> f64 {
        self.re.signum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rule against the hand derivative of a function of one variable.
    #[test]
    fn rules_match_hand_derivatives() {
        let x = Dual::one(0.7, 1.0);
        let close = |d: Dual, v: f64, s: f64| {
            assert!(
                (d.re - v).abs() < 1e-15 && (d.eps[0] - s).abs() < 1e-14,
                "{d:?} {v} {s}"
            );
        };
        close(x * x * 3.0, 1.47, 4.2);
        close(Dual::cst(1.0) / x, 1.0 / 0.7, -1.0 / 0.49);
        close(x / (x + 1.0), 0.7 / 1.7, 1.0 / (1.7 * 1.7));
        close(x.sqrt(), 0.7f64.sqrt(), 0.5 / 0.7f64.sqrt());
        close(x.ln(), 0.7f64.ln(), 1.0 / 0.7);
        close(x.exp(), 0.7f64.exp(), 0.7f64.exp());
        close(x.powf(2.5), 0.7f64.powf(2.5), 2.5 * 0.7f64.powf(1.5));
        close(x.acos(), 0.7f64.acos(), -1.0 / (1.0 - 0.49f64).sqrt());
        close((-x).abs(), 0.7, 1.0);
        close(x - x * 2.0, -0.7, -1.0);
        close(-x + 2.0, 1.3, -1.0);
        let mut s = x;
        s += x;
        close(s, 1.4, 2.0);
        assert_eq!(x.signum(), 1.0);
    }

    /// The kinks pick the branch of the value; a constant stays constant at √0.
    #[test]
    fn kinks_and_constants() {
        let x = Dual::one(2.0, 1.0);
        assert_eq!(x.max(1.0), x);
        assert_eq!(x.max(3.0), Dual::cst(3.0));
        assert_eq!(x.min(1.0), Dual::cst(1.0));
        assert_eq!(x.min(3.0), x);
        assert_eq!(x.clamp(0.0, 1.0), Dual::cst(1.0));
        assert_eq!(x.clamp(3.0, 4.0), Dual::cst(3.0));
        assert_eq!(x.clamp(0.0, 4.0), x);
        assert_eq!(Dual::cst(0.0).sqrt(), Dual::cst(0.0));
        assert!(Dual::one(0.0, 1.0).sqrt().eps[0].is_infinite());
        assert!(x > 1.5 && x < Dual::cst(2.5) && x == 2.0);
        assert_eq!(Dual::cst(4.0).re(), 4.0);
    }

    /// Every rule of [`DualN`] gives, lane by lane, what the one-lane [`Dual`] gives
    /// along that lane: the lanes do not mix.
    #[test]
    fn multi_direction_dual_matches_dual_per_lane() {
        let a = DualN::<3>::new(0.7, [1.0, 0.0, -2.0]);
        let b = DualN::<3>::new(1.9, [0.5, 3.0, 0.0]);
        let f = |x: DualN<3>, y: DualN<3>| {
            (x * y / (y - 0.3) + x.sqrt() * y.ln() + (-x).abs().exp() * 2.0).powf(1.5)
                + (x / 2.0).acos()
        };
        let g = |x: Dual, y: Dual| {
            (x * y / (y - 0.3) + x.sqrt() * y.ln() + (-x).abs().exp() * 2.0).powf(1.5)
                + (x / 2.0).acos()
        };
        let r = f(a, b);
        for k in 0..3 {
            let s = g(Dual::one(a.re, a.eps[k]), Dual::one(b.re, b.eps[k]));
            assert!((r.re - s.re).abs() < 1e-15 && (r.eps[k] - s.eps[0]).abs() < 1e-13);
        }
        assert!(r.eps[1] != 0.0);
        assert_eq!(a.max(1.0), DualN::cst(1.0));
        assert_eq!(a.clamp(0.0, 0.5).eps, [0.0; 3]);
    }
}
