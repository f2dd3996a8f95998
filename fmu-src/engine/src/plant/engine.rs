//! Assembly of the 15-state right-hand side (docs/model.md §4–5) from the components.
//!
//! State order (docs/model.md §4.2): p_af, T_af, p_c, T_c, p_ic, T_ic, p_im, T_im, p_em, T_em,
//! p_es, T_es, ω_tc, z1, z2 (Pa, K, rad/s, %).

use super::actuator;
use super::air_filter::air_filter_flow;
use super::compressor::compressor;
use super::control_volume::{control_volume, Port};
use super::cylinder::cylinder;
use super::derived::{Derived, InputTerms};
use super::exhaust_system::exhaust_system_flow;
use super::exhaust_temperature::manifold_inlet_temperature;
use super::intercooler::{intercooler_flow, outlet_temperature};
use super::parameters::Parameters;
use super::scalar::{Dual, DualN, Scalar};
use super::signals::{Inputs, Outputs, State, N_STATES};
use super::throttle::throttle_flow;
use super::torque::{engine_torque, fmep_at};
use super::turbine::turbine;
use super::turbo_shaft::{acceleration, clamp_speed, omega_div};
use super::wastegate::wastegate_flow;
use crate::solver::jacobian::{grouped_fd_with, ColumnGroups};
use crate::solver::OdeSystem;
use nalgebra::SVector;
use std::sync::OnceLock;

/// Index of p_af [Pa] in the state vector.
pub const P_AF: usize = 0;
/// Index of T_af [K].
pub const T_AF: usize = 1;
/// Index of p_c = p_ac [Pa].
pub const P_C: usize = 2;
/// Index of T_c [K].
pub const T_C: usize = 3;
/// Index of p_ic [Pa].
pub const P_IC: usize = 4;
/// Index of T_ic [K].
pub const T_IC: usize = 5;
/// Index of p_im [Pa].
pub const P_IM: usize = 6;
/// Index of T_im [K].
pub const T_IM: usize = 7;
/// Index of p_em [Pa].
pub const P_EM: usize = 8;
/// Index of T_em [K].
pub const T_EM: usize = 9;
/// Index of p_es [Pa].
pub const P_ES: usize = 10;
/// Index of T_es [K].
pub const T_ES: usize = 11;
/// Index of ω_tc [rad/s].
pub const OMEGA_TC: usize = 12;
/// Index of the first WG lag z1 [%].
pub const Z1: usize = 13;
/// Index of the second WG lag z2 [%].
pub const Z2: usize = 14;

/// Guard: pressures are read as max(p, P_FLOOR) [Pa] in the RHS, so that a trial
/// state of an integrator never yields NaN (physical states are ≫ 1 kPa).
pub const P_FLOOR: f64 = 100.0;
/// Guard: temperatures are read as max(T, T_FLOOR) [K] in the RHS.
pub const T_FLOOR: f64 = 10.0;

/// Typical magnitudes of the states, in state order (for tolerances, finite
/// differences and the scaling of the steady-state Newton iteration); the FMU's state
/// variables declare them as their nominal values.
pub const NOMINALS: [f64; N_STATES] = [
    1e5, 300.0, 1e5, 300.0, 1e5, 300.0, 1e5, 300.0, 1e5, 1000.0, 1e5, 1000.0, 1e4, 10.0, 10.0,
];

/// [`NOMINALS`] as a state vector.
pub fn nominal() -> State {
    State::from_column_slice(&NOMINALS)
}

/// The cold initial state of docs/model.md §8.1: all pressures p_amb, intake temperatures T_amb,
/// T_em = T_es = 900 K, ω_tc = 12000 rad/s, z1 = z2 = x_s at p_ac = p_bc = p_amb.
pub fn cold_state(par: &Parameters, u: &Inputs) -> State {
    let mut x = State::zeros();
    for i in [P_AF, P_C, P_IC, P_IM, P_EM, P_ES] {
        x[i] = par.p_amb;
    }
    for i in [T_AF, T_C, T_IC, T_IM] {
        x[i] = par.t_amb;
    }
    x[T_EM] = COLD_T_EXHAUST;
    x[T_ES] = COLD_T_EXHAUST;
    x[OMEGA_TC] = COLD_OMEGA_TC;
    let (_, xs) = actuator::static_chain(par, u.u_wg, par.p_amb, par.p_amb, u.speed);
    x[Z1] = xs;
    x[Z2] = xs;
    x
}

/// Cold-start exhaust temperature of docs/model.md §8.1 [K].
pub const COLD_T_EXHAUST: f64 = 900.0;
/// Cold-start turbo speed of docs/model.md §8.1 [rad/s].
pub const COLD_OMEGA_TC: f64 = 12000.0;

/// The full RHS: returns dx/dt and every algebraic output. Allocation-free.
///
/// Inputs are limited to their ranges: throttle to [0, 100] %, speed ≥ 0; the RHS
/// divides by max(ω_e, 1 rad/s). Derives the constants of `par` on every call: for
/// repeated evaluations use [`Dynamics::evaluate`].
pub fn derivatives(par: &Parameters, u: &Inputs, x: &State) -> (State, Outputs) {
    Dynamics::new(par, &Derived::new(par), *u).evaluate(x)
}

/// The directional derivative of [`derivatives`] at (x, u) along the state direction
/// `v` and the input direction `w` (the rates of u_wg, throttle and speed):
/// (∂f/∂x·v + ∂f/∂u·w, ∂y/∂x·v + ∂y/∂u·w), exact to rounding (forward-mode automatic
/// differentiation: one evaluation of the RHS in [`Dual`] numbers). At a kink of a
/// max/min/clamp the derivative is that of the branch the value lies on.
pub fn directional_derivative(
    par: &Parameters,
    d: &Derived,
    u: &Inputs,
    x: &State,
    v: &State,
    w: &Inputs,
) -> (State, Outputs) {
    let it = InputTerms::at(
        par,
        Dual::one(u.u_wg, w.u_wg),
        Dual::one(u.throttle, w.throttle),
        Dual::one(u.speed, w.speed),
    );
    let xd = SVector::<Dual, N_STATES>::from_fn(|i, _| Dual::one(x[i], v[i]));
    let (f, y) = evaluate(par, d, &it, &xd);
    (f.map(|z| z.eps[0]), y.map(|z| z.eps[0]))
}

/// [`derivatives`] with the derived constants `d` of `par` and the input terms `it`
/// of the inputs, in numbers of type `S`: `f64`, or [`Dual`] for the directional
/// derivative along the direction carried by `it` and `x`.
#[inline(always)]
pub fn evaluate<S: Scalar>(
    par: &Parameters,
    d: &Derived,
    it: &InputTerms<S>,
    x: &SVector<S, N_STATES>,
) -> (SVector<S, N_STATES>, Outputs<S>) {
    let p = |i: usize| x[i].max(P_FLOOR);
    let t = |i: usize| x[i].max(T_FLOOR);
    let (p_af, t_af, p_c, t_c, p_ic, t_ic) = (p(P_AF), t(T_AF), p(P_C), t(T_C), p(P_IC), t(T_IC));
    let (p_im, t_im, p_em, t_em, p_es, t_es) =
        (p(P_IM), t(T_IM), p(P_EM), t(T_EM), p(P_ES), t(T_ES));
    let omega = clamp_speed(par, x[OMEGA_TC]);
    let w_eng = it.omega_e;
    let (air, exh) = (&d.air, &d.exhaust);

    // flows
    let af = air_filter_flow(par, p_af, t_af);
    let comp = compressor(par, d, p_af, t_af, p_c, omega);
    let ic = intercooler_flow(par, p_c, t_c, p_ic, t_ic);
    let t_ic_out = outlet_temperature(par, t_c);
    let th = throttle_flow(&d.throttle, it.a_th, p_ic, t_ic, p_im, t_im);
    let cyl = cylinder(par, d, p_im, t_im, p_em, w_eng);
    let t_em_in = manifold_inlet_temperature(par, d, cyl.w_e);
    let turb = turbine(par, d, p_em, t_em, p_es, omega);
    let (p_wg, x_s) = actuator::static_chain_at(par, it.wg_blend, it.p0, p_c, p_af);
    let x_wg = actuator::position(par, x_s, x[Z1], x[Z2]);
    let wg = wastegate_flow(par, &d.wastegate, x_wg, p_em, t_em, p_es, t_es);
    let es = exhaust_system_flow(par, p_es, t_es);

    // volumes (E4); each Port carries the temperature the stream has on entry
    let v_af = control_volume(
        air,
        par.v_af,
        p_af,
        t_af,
        &[
            Port {
                w: af.w,
                t_in: S::cst(par.t_amb),
            },
            Port {
                w: -comp.w_c,
                t_in: t_c,
            },
        ],
    );
    let v_c = control_volume(
        air,
        par.v_c,
        p_c,
        t_c,
        &[
            Port {
                w: comp.w_c,
                t_in: comp.t_out,
            },
            Port {
                w: -ic.w,
                t_in: t_ic,
            },
        ],
    );
    let v_ic = control_volume(
        air,
        par.v_ic,
        p_ic,
        t_ic,
        &[
            Port {
                w: ic.w,
                t_in: t_ic_out,
            },
            Port {
                w: -th.w,
                t_in: t_im,
            },
        ],
    );
    let v_im = control_volume(
        air,
        par.v_im,
        p_im,
        t_im,
        &[
            Port {
                w: th.w,
                t_in: t_ic,
            },
            Port {
                w: -cyl.w_ac,
                t_in: t_im,
            },
        ],
    );
    let v_em = control_volume(
        exh,
        par.v_em,
        p_em,
        t_em,
        &[
            Port {
                w: cyl.w_e,
                t_in: t_em_in,
            },
            Port {
                w: -turb.w_t,
                t_in: t_es,
            },
            Port {
                w: -wg.w,
                t_in: t_es,
            },
        ],
    );
    let v_es = control_volume(
        exh,
        par.v_es,
        p_es,
        t_es,
        &[
            Port {
                w: turb.w_t,
                t_in: turb.t_out,
            },
            Port {
                w: wg.w,
                t_in: t_em,
            },
            Port {
                w: -es.w,
                t_in: S::cst(par.t_amb),
            },
        ],
    );
    let d_omega = acceleration(par, x[OMEGA_TC], turb.tq_t, comp.tq_c);
    let (dz1, dz2) = actuator::lag_rates(par, x_s, x[Z1], x[Z2]);

    let dx = SVector::from_column_slice(&[
        v_af.dp, v_af.dt, v_c.dp, v_c.dt, v_ic.dp, v_ic.dt, v_im.dp, v_im.dt, v_em.dp, v_em.dt,
        v_es.dp, v_es.dt, d_omega, dz1, dz2,
    ]);
    let out = Outputs {
        p_ac: p_c,
        x_wg,
        p_wg,
        p_bc: p_af,
        p_ic,
        p_im,
        t_im,
        p_em,
        t_em,
        omega_tc: omega,
        w_af: af.w,
        w_c: comp.w_c,
        w_wg: wg.w,
        tq_e: engine_torque(
            par,
            fmep_at(par, it.fmep_speed, p_im),
            cyl.w_f,
            p_im,
            p_em,
            omega_div(w_eng),
        ),
        t_af,
        t_c,
        t_ic,
        p_es,
        t_es,
        w_ic: ic.w,
        w_th: th.w,
        w_ac: cyl.w_ac,
        w_e: cyl.w_e,
        w_t: turb.w_t,
        w_es: es.w,
        x_s,
        eta_c: comp.eta_c,
        eta_t: turb.eta_t,
        eta_vol: cyl.eta_vol,
        t_c_out: comp.t_out,
        t_em_in,
        t_t_out: turb.t_out,
        tq_c: comp.tq_c,
        tq_t: turb.tq_t,
    };
    (dx, out)
}

/// The plant as an [`OdeSystem`] for fixed inputs (exact Jacobian, [`exact_jacobian`]).
#[derive(Clone, Copy, Debug)]
pub struct Dynamics<'a> {
    /// Parameters.
    pub par: &'a Parameters,
    /// Their derived constants ([`Derived::new`] of `par`).
    pub derived: &'a Derived,
    /// Inputs held over the integration interval.
    pub u: Inputs,
    /// The input terms of `u`.
    pub terms: InputTerms,
}

impl<'a> Dynamics<'a> {
    /// The system for parameters `par` with derived constants `derived` (of `par`)
    /// and inputs `u`.
    pub fn new(par: &'a Parameters, derived: &'a Derived, u: Inputs) -> Dynamics<'a> {
        Dynamics {
            par,
            derived,
            u,
            terms: InputTerms::new(par, &u),
        }
    }
    /// dx/dt and every algebraic output at `x` (as [`derivatives`]).
    pub fn evaluate(&self, x: &State) -> (State, Outputs) {
        evaluate(self.par, self.derived, &self.terms, x)
    }
}

/// Which states each derivative depends on (row i: the states f_i may depend on),
/// from the connections of docs/model.md §5.2 (conservative: reverse flows included). The
/// wastegate flow depends on p_c, p_af (through p_wg, x_s) and on z1, z2.
#[rustfmt::skip]
const DEPENDENCIES: [&[usize]; N_STATES] = [
    &[P_AF, T_AF, P_C, T_C, OMEGA_TC],                                  // p_af
    &[P_AF, T_AF, P_C, T_C, OMEGA_TC],                                  // T_af
    &[P_AF, T_AF, P_C, T_C, P_IC, T_IC, OMEGA_TC],                      // p_c
    &[P_AF, T_AF, P_C, T_C, P_IC, T_IC, OMEGA_TC],                      // T_c
    &[P_C, T_C, P_IC, T_IC, P_IM, T_IM],                                // p_ic
    &[P_C, T_C, P_IC, T_IC, P_IM, T_IM],                                // T_ic
    &[P_IC, T_IC, P_IM, T_IM, P_EM],                                    // p_im
    &[P_IC, T_IC, P_IM, T_IM, P_EM],                                    // T_im
    &[P_AF, P_C, P_IM, T_IM, P_EM, T_EM, P_ES, T_ES, OMEGA_TC, Z1, Z2], // p_em
    &[P_AF, P_C, P_IM, T_IM, P_EM, T_EM, P_ES, T_ES, OMEGA_TC, Z1, Z2], // T_em
    &[P_AF, P_C, P_EM, T_EM, P_ES, T_ES, OMEGA_TC, Z1, Z2],             // p_es
    &[P_AF, P_C, P_EM, T_EM, P_ES, T_ES, OMEGA_TC, Z1, Z2],             // T_es
    &[P_AF, T_AF, P_C, P_EM, T_EM, P_ES, OMEGA_TC],                     // ω_tc
    &[P_AF, P_C, Z1],                                                   // z1
    &[Z1, Z2],                                                          // z2
];

/// The structural sparsity of ∂f/∂x (see [`DEPENDENCIES`]).
pub fn sparsity() -> crate::solver::jacobian::Sparsity<N_STATES> {
    let mut p = [[false; N_STATES]; N_STATES];
    for (i, row) in DEPENDENCIES.iter().enumerate() {
        for &j in row.iter() {
            p[i][j] = true;
        }
    }
    p
}

/// The column groups of [`sparsity`], computed on first use.
pub fn column_groups() -> &'static ColumnGroups<N_STATES> {
    static GROUPS: OnceLock<ColumnGroups<N_STATES>> = OnceLock::new();
    GROUPS.get_or_init(|| ColumnGroups::new(&sparsity()))
}

/// Directions carried by the dual numbers of [`exact_jacobian`]: one per column group
/// of [`sparsity`] (the test `jacobian_lanes_are_the_column_groups` keeps them equal).
pub const JACOBIAN_LANES: usize = 11;

/// The exact ∂f/∂x at (x, u) by forward-mode automatic differentiation in one
/// evaluation of the RHS in [`DualN`] numbers, one direction per column group of
/// [`sparsity`]: the columns of group g are seeded together in lane g, and since no
/// row depends on two columns of a group, lane g of f_i is ∂f_i/∂x_j for the one
/// column j of the group in row i's pattern. Entries outside the pattern are zero.
/// Returns the number of RHS evaluations spent (1), or, should the groups outnumber
/// the lanes, falls back to grouped finite differences.
pub fn exact_jacobian(
    sys: &Dynamics,
    x: &State,
    jac: &mut nalgebra::SMatrix<f64, N_STATES, N_STATES>,
) -> usize {
    let groups = column_groups();
    if groups.n_groups > JACOBIAN_LANES {
        let mut f0 = State::zeros();
        sys.rhs(0.0, x, &mut f0);
        return grouped_fd_with(sys, groups, 0.0, x, &f0, jac) + 1;
    }
    type D = DualN<JACOBIAN_LANES>;
    let u = &sys.u;
    let it = InputTerms::at(sys.par, D::cst(u.u_wg), D::cst(u.throttle), D::cst(u.speed));
    let xd = SVector::<D, N_STATES>::from_fn(|j, _| {
        let mut eps = [0.0; JACOBIAN_LANES];
        eps[groups.group[j]] = 1.0;
        D::new(x[j], eps)
    });
    let f = evaluate(sys.par, sys.derived, &it, &xd).0;
    jac.fill(0.0);
    for j in 0..N_STATES {
        for i in 0..N_STATES {
            if groups.pattern[i][j] {
                jac[(i, j)] = f[i].eps[groups.group[j]];
            }
        }
    }
    1
}

impl OdeSystem<N_STATES> for Dynamics<'_> {
    fn rhs(&self, _t: f64, x: &SVector<f64, N_STATES>, dxdt: &mut SVector<f64, N_STATES>) {
        *dxdt = self.evaluate(x).0;
    }
    /// Exact Jacobian ([`exact_jacobian`]): one RHS evaluation in dual numbers.
    fn jacobian(
        &self,
        _t: f64,
        x: &SVector<f64, N_STATES>,
        _f0: &SVector<f64, N_STATES>,
        jac: &mut nalgebra::SMatrix<f64, N_STATES, N_STATES>,
    ) -> usize {
        exact_jacobian(self, x, jac)
    }
    fn nominal(&self) -> SVector<f64, N_STATES> {
        nominal()
    }
    fn jacobian_sparsity(&self) -> Option<crate::solver::jacobian::Sparsity<N_STATES>> {
        Some(sparsity())
    }
    /// Autonomous: the inputs are held, f does not depend on t.
    fn time_derivative(
        &self,
        _t: f64,
        _x: &SVector<f64, N_STATES>,
        _f0: &SVector<f64, N_STATES>,
        dfdt: &mut SVector<f64, N_STATES>,
    ) -> usize {
        dfdt.fill(0.0);
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::steady;

    /// The exact Jacobian (one multi-direction dual evaluation) equals, column by column,
    /// the directional derivative along each unit vector (to rounding), and agrees with
    /// the cached grouped finite differences to their truncation error; the cached
    /// grouping gives the FD Jacobian of the per-call grouping bit for bit.
    #[test]
    fn exact_jacobian_matches_directional_derivatives_and_fd() {
        let par = Parameters::default();
        let d = Derived::new(&par);
        let u = Inputs {
            u_wg: 44.0,
            throttle: 100.0,
            speed: 2500.0,
        };
        let x = steady::solve(&par, &u).unwrap().x;
        let sys = Dynamics::new(&par, &d, u);
        let mut f0 = State::zeros();
        sys.rhs(0.0, &x, &mut f0);
        let mut exact = nalgebra::SMatrix::<f64, N_STATES, N_STATES>::zeros();
        let n = sys.jacobian(0.0, &x, &f0, &mut exact);
        assert_eq!(n, 1);
        assert!(exact[(P_C, P_C)] < 0.0);
        let scale = nominal();
        for j in 0..N_STATES {
            let mut v = State::zeros();
            v[j] = 1.0;
            let zero = Inputs {
                u_wg: 0.0,
                throttle: 0.0,
                speed: 0.0,
            };
            let col = directional_derivative(&par, &d, &u, &x, &v, &zero).0;
            for i in 0..N_STATES {
                let tol = 1e-12 * col[i].abs().max(1e-300);
                assert!(
                    (exact[(i, j)] - col[i]).abs() <= tol,
                    "J[{i}][{j}] = {} vs {}",
                    exact[(i, j)],
                    col[i]
                );
            }
        }
        let mut a = nalgebra::SMatrix::<f64, N_STATES, N_STATES>::zeros();
        let mut b = a;
        let m =
            crate::solver::jacobian::grouped_fd_with(&sys, column_groups(), 0.0, &x, &f0, &mut a);
        let k = crate::solver::jacobian::grouped_fd(&sys, &sparsity(), 0.0, &x, &f0, &mut b);
        assert_eq!((m, a), (k, b));
        // FD vs exact, in the scaled norm of each row (entries · nominal_j / nominal_i)
        for i in 0..N_STATES {
            let row_max = (0..N_STATES)
                .map(|j| (exact[(i, j)] * scale[j]).abs())
                .fold(0.0, f64::max);
            for j in 0..N_STATES {
                let err = ((a[(i, j)] - exact[(i, j)]) * scale[j]).abs();
                assert!(err <= 1e-5 * row_max, "FD J[{i}][{j}] off by {err:e}");
            }
        }
    }

    /// The dual numbers of [`exact_jacobian`] carry exactly one lane per column group.
    #[test]
    fn jacobian_lanes_are_the_column_groups() {
        assert_eq!(column_groups().n_groups, JACOBIAN_LANES);
    }

    /// The sparsity pattern is conservative: the dense FD Jacobian has no entry
    /// outside it, at states across the envelope (and with reverse flows).
    #[test]
    fn sparsity_pattern_is_conservative() {
        let pattern = sparsity();
        for dynamics_on in [true, false] {
            let par = Parameters {
                position_dynamics: dynamics_on,
                ..Parameters::default()
            };
            let mut states = vec![];
            for (speed, throttle, u_wg) in [
                (2500.0, 100.0, 44.0),
                (4500.0, 30.0, 20.0),
                (6000.0, 100.0, 100.0),
            ] {
                let u = Inputs {
                    u_wg,
                    throttle,
                    speed,
                };
                states.push((u, steady::solve(&par, &u).unwrap().x));
            }
            // a state with reverse flows everywhere (pressures rising downstream)
            let u = Inputs {
                u_wg: 5.0,
                throttle: 50.0,
                speed: 3000.0,
            };
            let mut x = cold_state(&par, &u);
            for (k, i) in [P_AF, P_C, P_IC, P_IM, P_EM, P_ES].iter().enumerate() {
                x[*i] = 1.1e5 + 1e4 * k as f64;
            }
            x[Z1] = 30.0;
            x[Z2] = 20.0;
            states.push((u, x));
            let d = Derived::new(&par);
            for (u, x) in states {
                let sys = Dynamics::new(&par, &d, u);
                let mut f0 = State::zeros();
                sys.rhs(0.0, &x, &mut f0);
                let mut jac = nalgebra::SMatrix::<f64, N_STATES, N_STATES>::zeros();
                crate::solver::jacobian::dense_fd(&sys, 0.0, &x, &f0, &mut jac);
                for i in 0..N_STATES {
                    for j in 0..N_STATES {
                        if !pattern[i][j] {
                            assert!(
                                jac[(i, j)] == 0.0,
                                "∂f{i}/∂x{j} = {} outside the pattern",
                                jac[(i, j)]
                            );
                        }
                    }
                }
            }
        }
    }
}
