//! Standard-transient benchmark of the candidate integrators (issue: Numerics).
//!
//! Transient: throttle 100 %, 2500 rpm, u_wg square wave 30 % / 60 % with a 4 s
//! period (30 % first), 100 s, inputs held over each communication step, starting at
//! the steady state for u_wg = 30 %. Reported per method and rtol: real-time factor
//! (simulated s per wall s), µs per communication step, rhs evaluations, steps,
//! rejections, and max |p_ac − p_ac_ref| at the communication points against a
//! converged run (ROS34PW2, rtol 1e-10, 1 ms), cross-checked with DOPRI5 at 1e-10.
//!
//! Run: `cargo bench -p fmu-src --bench transient` (release). Plain `Instant`
//! timing, one run per row (the machine is shared: expect ±20 % noise).

#[path = "common/synthetic.rs"]
mod synthetic;

use nalgebra::SVector;
use std::time::Instant;
use synthetic::{SynthInputs, Synthetic};
use wastegate_engine::solver::{
    Dopri5, Integrator, OdeSystem, Ros34pw2, SolverError, SolverStats, TrBdf2,
};

/// Simulated time [s].
const T_END: f64 = 100.0;
/// Square-wave period [s] and levels [%].
const PERIOD: f64 = 4.0;
const U_LOW: f64 = 30.0;
const U_HIGH: f64 = 60.0;
/// Accuracy target on p_ac [Pa] (0.05 kPa).
const TARGET_PA: f64 = 50.0;
/// Reference tolerance.
const RTOL_REF: f64 = 1e-10;
/// Tolerances scanned.
const RTOLS: [f64; 5] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7];

/// u_wg [%] held over the communication step starting at k·h.
fn u_wg(k: usize, h: f64) -> f64 {
    // Integer arithmetic on the grid avoids round-off at the switching times.
    let steps_per_half = (PERIOD / 2.0 / h).round() as usize;
    if (k / steps_per_half).is_multiple_of(2) {
        U_LOW
    } else {
        U_HIGH
    }
}

/// One simulated transient.
struct Run {
    /// p_ac [Pa] at t = k·h, k = 0..=n.
    p_ac: Vec<f64>,
    /// Communication step [s].
    h: f64,
    /// Wall time [s].
    wall: f64,
    stats: SolverStats,
}

/// A system to benchmark: builds the ODE for held inputs and gives p_ac.
trait Case<const N: usize> {
    type Sys<'a>: OdeSystem<N>
    where
        Self: 'a;
    fn name(&self) -> &'static str;
    fn system(&self, u_wg: f64) -> Self::Sys<'_>;
    fn initial(&self) -> SVector<f64, N>;
    fn p_ac(&self, x: &SVector<f64, N>) -> f64;
}

/// Run the standard transient with communication step `h` [s].
fn simulate<const N: usize, C: Case<N>, I: Integrator<N>>(
    case: &C,
    mut integ: I,
    rtol: f64,
    h: f64,
) -> Result<Run, SolverError> {
    integ.set_rtol(rtol);
    integ.reset_stats();
    let n = (T_END / h).round() as usize;
    let mut x = case.initial();
    let mut p_ac = Vec::with_capacity(n + 1);
    p_ac.push(case.p_ac(&x));
    let start = Instant::now();
    for k in 0..n {
        let sys = case.system(u_wg(k, h));
        integ.integrate(&sys, k as f64 * h, (k + 1) as f64 * h, &mut x)?;
        p_ac.push(case.p_ac(&x));
    }
    let wall = start.elapsed().as_secs_f64();
    Ok(Run {
        p_ac,
        h,
        wall,
        stats: integ.stats(),
    })
}

/// max |p_ac − p_ac_ref| [Pa] at the communication points of `run` (the reference
/// grid must contain them).
fn max_dev(run: &Run, reference: &Run) -> f64 {
    let stride = (run.h / reference.h).round() as usize;
    run.p_ac
        .iter()
        .enumerate()
        .map(|(k, p)| (p - reference.p_ac[k * stride]).abs())
        .fold(0.0, f64::max)
}

fn header() {
    println!(
        "{:<9} {:>7} {:>6} {:>9} {:>9} {:>10} {:>8} {:>6} {:>10}",
        "method", "rtol", "h_comm", "RTF [x]", "us/comm", "rhs", "steps", "rej", "err [Pa]"
    );
}

fn row(name: &str, rtol: f64, run: &Run, err: f64) {
    let n_comm = run.p_ac.len() - 1;
    println!(
        "{:<9} {:>7.0e} {:>6} {:>9.0} {:>9.2} {:>10} {:>8} {:>6} {:>10.3}{}",
        name,
        rtol,
        format!("{}ms", (run.h * 1e3).round()),
        T_END / run.wall,
        run.wall / n_comm as f64 * 1e6,
        run.stats.rhs_evals,
        run.stats.steps,
        run.stats.rejected,
        err,
        if err <= TARGET_PA { "" } else { "  > target" }
    );
}

/// Which integrator a row uses.
#[derive(Clone, Copy)]
enum Method {
    Ros34pw2,
    TrBdf2,
    Dopri5,
}

impl Method {
    const ALL: [Method; 3] = [Method::Ros34pw2, Method::TrBdf2, Method::Dopri5];
    fn name(self) -> &'static str {
        match self {
            Method::Ros34pw2 => "ROS34PW2",
            Method::TrBdf2 => "TR-BDF2",
            Method::Dopri5 => "DOPRI5",
        }
    }
    fn run<const N: usize, C: Case<N>>(
        self,
        case: &C,
        rtol: f64,
        h: f64,
    ) -> Result<Run, SolverError> {
        match self {
            Method::Ros34pw2 => simulate(case, Ros34pw2::<N>::default(), rtol, h),
            Method::TrBdf2 => simulate(case, TrBdf2::<N>::default(), rtol, h),
            Method::Dopri5 => simulate(case, Dopri5::<N>::default(), rtol, h),
        }
    }
}

/// The full table for one case.
fn benchmark<const N: usize, C: Case<N>>(case: &C) {
    println!("\n=== {} ===", case.name());
    let reference = Method::Ros34pw2
        .run(case, RTOL_REF, 1e-3)
        .expect("reference run");
    let check = Method::Dopri5.run(case, RTOL_REF, 1e-3).expect("check run");
    println!(
        "reference: ROS34PW2 rtol {RTOL_REF:.0e} at 1 ms ({} steps, {:.2} s wall); \
         |ROS34PW2 − DOPRI5| at rtol {RTOL_REF:.0e}: {:.2e} Pa",
        reference.stats.steps,
        reference.wall,
        max_dev(&check, &reference)
    );
    let p_min = reference.p_ac.iter().cloned().fold(f64::INFINITY, f64::min);
    let p_max = reference.p_ac.iter().cloned().fold(0.0, f64::max);
    println!(
        "p_ac range on the transient: {:.2}–{:.2} kPa",
        p_min / 1e3,
        p_max / 1e3
    );
    header();
    for h in [1e-2, 1e-3] {
        for m in Method::ALL {
            for rtol in RTOLS {
                match m.run(case, rtol, h) {
                    Ok(run) => row(m.name(), rtol, &run, max_dev(&run, &reference)),
                    Err(e) => println!("{:<9} {rtol:>7.0e} failed: {e}", m.name()),
                }
            }
        }
    }
    println!("\ncommunication-step independence: same input history, 1 ms vs 100 ms,");
    println!("max |Δp_ac| at the shared (100 ms) times:");
    for m in [Method::Ros34pw2, Method::TrBdf2] {
        for rtol in RTOLS {
            let fine = m.run(case, rtol, 1e-3);
            let coarse = m.run(case, rtol, 1e-1);
            match (fine, coarse) {
                (Ok(f), Ok(c)) => {
                    let d = max_dev(&c, &f);
                    println!(
                        "{:<9} {rtol:>7.0e} {:>10.3} Pa{}   (100 ms: RTF {:.0}, err vs ref {:.3} Pa)",
                        m.name(),
                        d,
                        if d <= TARGET_PA { "" } else { "  > target" },
                        T_END / c.wall,
                        max_dev(&c, &reference)
                    );
                }
                _ => println!("{:<9} {rtol:>7.0e} failed", m.name()),
            }
        }
    }
}

/// The synthetic 15-state stiff model.
struct SyntheticCase {
    x0: SVector<f64, 15>,
}

impl SyntheticCase {
    fn new() -> Self {
        // Steady state for u_wg = 30 %: pre-simulate from cold for 60 s, tight tol.
        let sys = Synthetic {
            u: SynthInputs {
                u_wg: U_LOW,
                throttle: 100.0,
                speed: 2500.0,
            },
        };
        let mut x = Synthetic::cold();
        let mut integ = Ros34pw2::<15>::with_rtol(1e-9);
        integ
            .integrate(&sys, 0.0, 60.0, &mut x)
            .expect("steady state");
        SyntheticCase { x0: x }
    }
}

impl Case<15> for SyntheticCase {
    type Sys<'a> = Synthetic;
    fn name(&self) -> &'static str {
        "synthetic 15-state stiff air path (eigenvalue near -1e4 1/s)"
    }
    fn system(&self, u_wg: f64) -> Synthetic {
        Synthetic {
            u: SynthInputs {
                u_wg,
                throttle: 100.0,
                speed: 2500.0,
            },
        }
    }
    fn initial(&self) -> SVector<f64, 15> {
        self.x0
    }
    fn p_ac(&self, x: &SVector<f64, 15>) -> f64 {
        Synthetic::p_ac(x)
    }
}

/// Eigenvalues of the FD Jacobian at x (real parts, via nalgebra's Schur form).
fn stiffness_report<const N: usize, S: OdeSystem<N>>(sys: &S, x: &SVector<f64, N>) {
    let mut f0 = SVector::<f64, N>::zeros();
    sys.rhs(0.0, x, &mut f0);
    let mut j = nalgebra::SMatrix::<f64, N, N>::zeros();
    sys.jacobian(0.0, x, &f0, &mut j);
    let dj = nalgebra::DMatrix::from_iterator(N, N, j.iter().cloned());
    let ev = dj.complex_eigenvalues();
    let mut re: Vec<f64> = ev.iter().map(|c| c.re).collect();
    re.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!(
        "Jacobian eigenvalue real parts at the start [1/s]: {}",
        re.iter()
            .map(|v| format!("{v:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!("|rhs| at the start (steadiness): {:.2e}", f0.norm());
}

fn main() {
    let synth = SyntheticCase::new();
    stiffness_report(&synth.system(U_LOW), &synth.x0);
    println!("steady p_ac (u_wg 30 %): {:.2} kPa", synth.x0[2] / 1e3);
    if std::env::var_os("TRANSIENT_QUICK").is_some() {
        return;
    }
    benchmark(&synth);
}
