//! Standard-transient benchmark of the candidate integrators.
//!
//! Transient: throttle 100 %, 2500 rpm, u_wg square wave 30 % / 60 % with a 4 s
//! period (30 % first), 100 s, inputs held over each communication step, starting at
//! the steady state for u_wg = 30 %. Reported per method and rtol: real-time factor
//! (simulated s per wall s), µs per communication step, rhs evaluations, steps,
//! rejections, and max |p_ac − p_ac_ref| at the communication points against a
//! converged run (ROS34PW2, rtol 1e-10, 1 ms), cross-checked with DOPRI5 at 1e-10.
//!
//! Cases: the plant (`plant::Dynamics` as the plant declares it, baseline
//! parameters, steady state from `Plant::initialize_steady`); the same with a forced
//! dense FD Jacobian ([`Patterned`]); a synthetic 15-state stiff air path, also with
//! a numerically detected sparsity pattern. Also rows for `Plant::advance` itself
//! (the FMU's path: default integrator, the plant's default rtol).
//!
//! Run: `cargo bench -p wastegate-engine --bench transient` (release). Plain `Instant`
//! timing plus the thread's CPU time (/proc/thread-self/schedstat), fastest of
//! [`REPEATS`] runs per row; RTF(cpu) is the figure to trust on a shared machine.
//! Env: TRANSIENT_SYNTHETIC_ONLY, TRANSIENT_PLANT_ONLY, TRANSIENT_NO_DENSE,
//! TRANSIENT_QUICK (stiffness report only), TRANSIENT_JAC_SCAN (only the plant's
//! Jacobian reuse scan).

#[path = "common/standard.rs"]
mod standard;
#[path = "common/synthetic.rs"]
mod synthetic;

use nalgebra::SVector;
use standard::{u_wg, PERIOD, T_END, U_HIGH, U_LOW};
use std::time::Instant;
use synthetic::{SynthInputs, Synthetic};
use wastegate_engine::solver::jacobian::Sparsity;
use wastegate_engine::solver::{
    Dopri5, Integrator, OdeSystem, Ros34pw2, SolverError, SolverStats, TrBdf2,
};

/// Accuracy target on p_ac [Pa] (0.05 kPa).
const TARGET_PA: f64 = 50.0;
/// Reference tolerance.
const RTOL_REF: f64 = 1e-10;
/// The reference integrator: ROS34PW2 with a fresh Jacobian every step (as before
/// Jacobian reuse, so references stay comparable across versions).
const REFERENCE: Method = Method::Ros34pw2K(1);
/// Jacobian reuse limits K scanned by the K table.
const JAC_REUSE_SCAN: [u32; 7] = [1, 2, 5, 10, 20, 50, 200];
/// State-move thresholds δ scanned (∞ = off).
const JAC_MOVE_SCAN: [f64; 5] = [f64::INFINITY, 1.0, 0.3, 0.1, 0.03];
/// Tolerances scanned.
const RTOLS: [f64; 5] = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7];

/// One simulated transient.
struct Run {
    /// p_ac [Pa] at t = k·h, k = 0..=n.
    p_ac: Vec<f64>,
    /// Communication step [s].
    h: f64,
    /// Wall time [s].
    wall: f64,
    /// CPU time of this thread [s] (= wall if unavailable).
    cpu: f64,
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

/// CPU time of the calling thread [s] from /proc/thread-self/schedstat (Linux;
/// robust against the machine being shared, unlike wall time).
fn cpu_time() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Timed repetitions per row; the fastest is reported (shared machine).
const REPEATS: usize = 3;

/// Run the standard transient with communication step `h` [s], [`REPEATS`] times;
/// the runs are bit-identical, the wall time is the minimum.
fn simulate<const N: usize, C: Case<N>, I: Integrator<N>>(
    case: &C,
    integ: I,
    rtol: f64,
    h: f64,
) -> Result<Run, SolverError> {
    let mut best = simulate_once(case, integ.clone(), rtol, h)?;
    for _ in 1..REPEATS {
        let r = simulate_once(case, integ.clone(), rtol, h)?;
        assert_eq!(r.p_ac, best.p_ac, "runs must be reproducible");
        if r.cpu < best.cpu {
            best = r;
        }
    }
    Ok(best)
}

fn simulate_once<const N: usize, C: Case<N>, I: Integrator<N>>(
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
    let cpu0 = cpu_time();
    for k in 0..n {
        let sys = case.system(u_wg(k, h));
        integ.integrate(&sys, k as f64 * h, (k + 1) as f64 * h, &mut x)?;
        p_ac.push(case.p_ac(&x));
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (cpu0, cpu_time()) {
        (Some(a), Some(b)) => b - a,
        _ => wall,
    };
    Ok(Run {
        p_ac,
        h,
        wall,
        cpu,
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
        "{:<9} {:>7} {:>6} {:>9} {:>9} {:>9} {:>10} {:>8} {:>6} {:>10}",
        "method",
        "rtol",
        "h_comm",
        "RTF(cpu)",
        "RTF(wall)",
        "us/comm",
        "rhs",
        "steps",
        "rej",
        "err [Pa]"
    );
}

fn row(name: &str, rtol: f64, run: &Run, err: f64) {
    let n_comm = run.p_ac.len() - 1;
    println!(
        "{:<9} {:>7.0e} {:>6} {:>9.0} {:>9.0} {:>9.2} {:>10} {:>8} {:>6} {:>10.3}{}",
        name,
        rtol,
        format!("{}ms", (run.h * 1e3).round()),
        T_END / run.cpu,
        T_END / run.wall,
        run.cpu / n_comm as f64 * 1e6,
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
    /// ROS34PW2 with its default Jacobian reuse limit.
    Ros34pw2,
    /// ROS34PW2 with at most K accepted steps per Jacobian (K = 1: fresh every step,
    /// the behaviour before Jacobian reuse).
    Ros34pw2K(u32),
    /// ROS34PW2 with state-move threshold δ for the Jacobian refresh (default K).
    Ros34pw2M(f64),
    TrBdf2,
    Dopri5,
}

impl Method {
    const ALL: [Method; 4] = [
        Method::Ros34pw2,
        Method::Ros34pw2K(1),
        Method::TrBdf2,
        Method::Dopri5,
    ];
    fn name(self) -> String {
        match self {
            Method::Ros34pw2 => "ROS34PW2".into(),
            Method::Ros34pw2K(k) => format!("ROS-J{k}"),
            Method::Ros34pw2M(d) => format!("ROS-M{d}"),
            Method::TrBdf2 => "TR-BDF2".into(),
            Method::Dopri5 => "DOPRI5".into(),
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
            Method::Ros34pw2M(d) => {
                let mut i = Ros34pw2::<N>::default();
                i.set_jac_move(d);
                simulate(case, i, rtol, h)
            }
            Method::Ros34pw2K(k) => {
                let mut i = Ros34pw2::<N>::default();
                i.set_jac_reuse(k);
                simulate(case, i, rtol, h)
            }
            Method::TrBdf2 => simulate(case, TrBdf2::<N>::default(), rtol, h),
            Method::Dopri5 => simulate(case, Dopri5::<N>::default(), rtol, h),
        }
    }
}

/// The full table for one case.
fn benchmark<const N: usize, C: Case<N>>(case: &C, methods: &[Method]) {
    println!("\n=== {} ===", case.name());
    let reference = REFERENCE.run(case, RTOL_REF, 1e-3).expect("reference run");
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
        for &m in methods {
            for rtol in RTOLS {
                match m.run(case, rtol, h) {
                    Ok(run) => row(&m.name(), rtol, &run, max_dev(&run, &reference)),
                    Err(e) => println!("{:<9} {rtol:>7.0e} failed: {e}", m.name()),
                }
            }
        }
    }
    println!("\ncommunication-step independence: same input history, 1 ms vs 100 ms,");
    println!("max |Δp_ac| at the shared (100 ms) times:");
    for &m in methods.iter().filter(|m| !matches!(m, Method::Dopri5)) {
        for rtol in RTOLS {
            let fine = m.run(case, rtol, 1e-3);
            let coarse = m.run(case, rtol, 1e-1);
            match (fine, coarse) {
                (Ok(f), Ok(c)) => {
                    let d = max_dev(&c, &f);
                    println!(
                        "{:<9} {rtol:>7.0e} {:>10.3} Pa{}   (100 ms: RTF(cpu) {:.0}, err vs ref {:.3} Pa)",
                        m.name(),
                        d,
                        if d <= TARGET_PA { "" } else { "  > target" },
                        T_END / c.cpu,
                        max_dev(&c, &reference)
                    );
                }
                _ => println!("{:<9} {rtol:>7.0e} failed", m.name()),
            }
        }
    }
}

/// A system wrapper that replaces the Jacobian sparsity declaration of `inner`:
/// `None` = dense finite differences, `Some` = the given pattern. Everything else
/// (rhs, nominal, ∂f/∂t) is forwarded.
struct Patterned<S> {
    inner: S,
    pattern: Option<Sparsity<15>>,
}

impl<S: OdeSystem<15>> OdeSystem<15> for Patterned<S> {
    fn rhs(&self, t: f64, x: &SVector<f64, 15>, d: &mut SVector<f64, 15>) {
        self.inner.rhs(t, x, d)
    }
    fn nominal(&self) -> SVector<f64, 15> {
        self.inner.nominal()
    }
    fn jacobian_sparsity(&self) -> Option<Sparsity<15>> {
        self.pattern
    }
    fn time_derivative(
        &self,
        t: f64,
        x: &SVector<f64, 15>,
        f0: &SVector<f64, 15>,
        dfdt: &mut SVector<f64, 15>,
    ) -> usize {
        self.inner.time_derivative(t, x, f0, dfdt)
    }
}

/// A case whose systems are wrapped in [`Patterned`].
struct PatternedCase<'c, C> {
    inner: &'c C,
    pattern: Option<Sparsity<15>>,
    name: &'static str,
}

impl<'c, C: Case<15>> PatternedCase<'c, C> {
    /// The same systems with dense FD Jacobians.
    fn dense(inner: &'c C) -> Self {
        PatternedCase {
            inner,
            pattern: None,
            name: "same, forced dense FD Jacobian",
        }
    }
    /// Detect the pattern numerically: union of the nonzeros of the dense FD
    /// Jacobian at states sampled along a converged transient, for both inputs.
    fn detected(inner: &'c C) -> Self {
        let mut pattern = [[false; 15]; 15];
        let mut integ = Ros34pw2::<15>::with_rtol(1e-8);
        let mut x = inner.initial();
        let h = 0.05;
        let n = (3.0 * PERIOD / h) as usize;
        for k in 0..n {
            for u in [U_LOW, U_HIGH] {
                let sys = inner.system(u);
                let mut f0 = SVector::<f64, 15>::zeros();
                sys.rhs(0.0, &x, &mut f0);
                let mut j = nalgebra::SMatrix::<f64, 15, 15>::zeros();
                wastegate_engine::solver::jacobian::dense_fd(&sys, 0.0, &x, &f0, &mut j);
                for (r, row) in pattern.iter_mut().enumerate() {
                    for (c, e) in row.iter_mut().enumerate() {
                        *e |= j[(r, c)] != 0.0;
                    }
                }
            }
            let sys = inner.system(u_wg(k, h));
            integ
                .integrate(&sys, k as f64 * h, (k + 1) as f64 * h, &mut x)
                .expect("pattern probe run");
        }
        let p = PatternedCase {
            inner,
            pattern: Some(pattern),
            name: "same, with the numerically detected sparsity pattern",
        };
        p.print_pattern();
        p
    }
    fn print_pattern(&self) {
        let Some(pattern) = &self.pattern else {
            return;
        };
        let nnz: usize = pattern.iter().flatten().filter(|&&e| e).count();
        let mut g = [0usize; 15];
        let groups = wastegate_engine::solver::jacobian::column_groups(pattern, &mut g);
        println!("detected Jacobian pattern: {nnz} of 225 nonzeros, {groups} column groups");
        for row in pattern {
            println!(
                "  {}",
                row.iter()
                    .map(|&e| if e { 'x' } else { '.' })
                    .collect::<String>()
            );
        }
    }
}

impl<C: Case<15>> Case<15> for PatternedCase<'_, C> {
    type Sys<'a>
        = Patterned<C::Sys<'a>>
    where
        Self: 'a;
    fn name(&self) -> &'static str {
        self.name
    }
    fn system(&self, u_wg: f64) -> Self::Sys<'_> {
        Patterned {
            inner: self.inner.system(u_wg),
            pattern: self.pattern,
        }
    }
    fn initial(&self) -> SVector<f64, 15> {
        self.inner.initial()
    }
    fn p_ac(&self, x: &SVector<f64, 15>) -> f64 {
        self.inner.p_ac(x)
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
    if let Some(p) = sys.jacobian_sparsity() {
        let nnz: usize = p.iter().flatten().filter(|&&e| e).count();
        let mut g = [0usize; N];
        let groups = wastegate_engine::solver::jacobian::column_groups(&p, &mut g);
        println!(
            "declared Jacobian pattern: {nnz} of {} nonzeros, {groups} FD column groups",
            N * N
        );
        for row in &p {
            println!(
                "  {}",
                row.iter()
                    .map(|&e| if e { 'x' } else { '.' })
                    .collect::<String>()
            );
        }
    }
}

/// The real plant through its `OdeSystem` (`plant::Dynamics`).
struct PlantCase {
    params: wastegate_engine::plant::Parameters,
    derived: wastegate_engine::plant::Derived,
    x0: SVector<f64, 15>,
}

fn plant_inputs(u_wg: f64) -> wastegate_engine::plant::Inputs {
    wastegate_engine::plant::Inputs {
        u_wg,
        throttle: 100.0,
        speed: 2500.0,
    }
}

impl PlantCase {
    fn new() -> Self {
        use wastegate_engine::plant::{Parameters, Plant};
        let params = Parameters::default();
        let mut plant = Plant::new(params.clone());
        plant
            .initialize_steady(&plant_inputs(U_LOW))
            .expect("steady state");
        PlantCase {
            derived: wastegate_engine::plant::Derived::new(&params),
            params,
            x0: *plant.state(),
        }
    }
}

impl Case<15> for PlantCase {
    type Sys<'a> = wastegate_engine::plant::Dynamics<'a>;
    fn name(&self) -> &'static str {
        "plant (plant::Dynamics as declared: sparsity pattern, df/dt = 0; baseline parameters)"
    }
    fn system(&self, u_wg: f64) -> Self::Sys<'_> {
        wastegate_engine::plant::Dynamics::new(&self.params, &self.derived, plant_inputs(u_wg))
    }
    fn initial(&self) -> SVector<f64, 15> {
        self.x0
    }
    fn p_ac(&self, x: &SVector<f64, 15>) -> f64 {
        x[2]
    }
}

/// The plant's own `advance` (what the FMU runs), at `rtol` (None = the plant's
/// default), against `reference` (p_ac on a 1 ms grid).
fn plant_advance_row(h: f64, rtol: Option<f64>, reference: &Run) {
    use wastegate_engine::plant::{Parameters, Plant};
    let mut plant = Plant::new(Parameters::default());
    if let Some(r) = rtol {
        plant.set_rtol(r);
    }
    plant
        .initialize_steady(&plant_inputs(U_LOW))
        .expect("steady");
    let n = (T_END / h).round() as usize;
    let mut p_ac = Vec::with_capacity(n + 1);
    p_ac.push(plant.state()[2]);
    let start = Instant::now();
    let cpu0 = cpu_time();
    for k in 0..n {
        plant
            .advance(&plant_inputs(u_wg(k, h)), h)
            .expect("advance");
        p_ac.push(plant.outputs(&plant_inputs(u_wg(k, h))).p_ac);
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = match (cpu0, cpu_time()) {
        (Some(a), Some(b)) => b - a,
        _ => wall,
    };
    let run = Run {
        p_ac,
        h,
        wall,
        cpu,
        stats: plant.stats(),
    };
    let name = match rtol {
        None => "advance*".to_string(),
        Some(_) => "advance".to_string(),
    };
    row(
        &name,
        rtol.unwrap_or(wastegate_engine::plant::DEFAULT_RTOL),
        &run,
        max_dev(&run, reference),
    );
}

/// Rows for `Plant::advance` at its default rtol (marked *) and at the solver's
/// default, for 1, 10 and 100 ms communication steps.
fn plant_advance_rows(pc: &PlantCase) {
    let reference = REFERENCE.run(pc, RTOL_REF, 1e-3).expect("reference run");
    println!(
        "\n=== Plant::advance (the FMU path; * = the plant's default rtol {:.0e}) ===",
        wastegate_engine::plant::DEFAULT_RTOL
    );
    header();
    for h in [1e-3, 1e-2, 1e-1] {
        plant_advance_row(h, None, &reference);
        plant_advance_row(h, Some(wastegate_engine::solver::DEFAULT_RTOL), &reference);
    }
}

/// The Jacobian reuse scan on the plant: per K and rtol, the 10 ms and 1 ms rows and
/// the 1 ms vs 100 ms difference.
fn jac_reuse_scan(pc: &PlantCase) {
    println!(
        "\n=== plant, ROS34PW2 Jacobian reuse scan (ROS-JK: ≤ K accepted steps per Jacobian) ==="
    );
    let reference = REFERENCE.run(pc, RTOL_REF, 1e-3).expect("reference run");
    header();
    for h in [1e-2, 1e-3] {
        for rtol in [1e-4, 1e-5, 1e-6] {
            for k in JAC_REUSE_SCAN {
                let m = Method::Ros34pw2K(k);
                match m.run(pc, rtol, h) {
                    Ok(run) => row(&m.name(), rtol, &run, max_dev(&run, &reference)),
                    Err(e) => println!("{:<9} {rtol:>7.0e} failed: {e}", m.name()),
                }
            }
        }
    }
    println!("\n1 ms vs 100 ms, max |Δp_ac| at the shared times:");
    for rtol in [1e-4, 1e-5, 1e-6] {
        for k in JAC_REUSE_SCAN {
            scan_100ms_row(pc, Method::Ros34pw2K(k), rtol, &reference);
        }
    }
    println!(
        "\n=== plant, ROS34PW2 state-move threshold scan (ROS-Mδ: refresh J when the state moved by > δ, relative; K = {}) ===",
        wastegate_engine::solver::rosenbrock::ROS34PW2_JAC_REUSE
    );
    header();
    for rtol in [1e-3, 1e-4, 1e-5] {
        for d in JAC_MOVE_SCAN {
            let m = Method::Ros34pw2M(d);
            match m.run(pc, rtol, 1e-2) {
                Ok(run) => row(&m.name(), rtol, &run, max_dev(&run, &reference)),
                Err(e) => println!("{:<9} {rtol:>7.0e} failed: {e}", m.name()),
            }
        }
    }
    println!("\n1 ms vs 100 ms, max |Δp_ac| at the shared times:");
    for rtol in [1e-3, 1e-4, 1e-5] {
        for d in JAC_MOVE_SCAN {
            scan_100ms_row(pc, Method::Ros34pw2M(d), rtol, &reference);
        }
    }
}

/// One "1 ms vs 100 ms" line of the scans.
fn scan_100ms_row(pc: &PlantCase, m: Method, rtol: f64, reference: &Run) {
    match (m.run(pc, rtol, 1e-3), m.run(pc, rtol, 1e-1)) {
        (Ok(f), Ok(c)) => println!(
            "{:<9} {rtol:>7.0e} {:>10.3} Pa   (100 ms: RTF(cpu) {:.0}, rhs {}, err vs ref {:.3} Pa)",
            m.name(),
            max_dev(&c, &f),
            T_END / c.cpu,
            c.stats.rhs_evals,
            max_dev(&c, reference)
        ),
        _ => println!("{:<9} {rtol:>7.0e} failed", m.name()),
    }
}

fn main() {
    let env = |k: &str| std::env::var_os(k).is_some();
    let quick = env("TRANSIENT_QUICK");
    if !env("TRANSIENT_SYNTHETIC_ONLY") {
        let pc = PlantCase::new();
        stiffness_report(&pc.system(U_LOW), &pc.x0);
        println!("steady p_ac (u_wg 30 %): {:.2} kPa", pc.x0[2] / 1e3);
        if env("TRANSIENT_JAC_SCAN") {
            jac_reuse_scan(&pc);
            return;
        }
        if !quick {
            plant_advance_rows(&pc);
            jac_reuse_scan(&pc);
            benchmark(&pc, &Method::ALL);
            if !env("TRANSIENT_NO_DENSE") {
                benchmark(
                    &PatternedCase::dense(&pc),
                    &[Method::Ros34pw2, Method::TrBdf2],
                );
            }
        }
    }
    if env("TRANSIENT_PLANT_ONLY") {
        return;
    }
    let synth = SyntheticCase::new();
    stiffness_report(&synth.system(U_LOW), &synth.x0);
    println!("steady p_ac (u_wg 30 %): {:.2} kPa", synth.x0[2] / 1e3);
    if quick {
        return;
    }
    benchmark(&synth, &Method::ALL);
    let sparse = PatternedCase::detected(&synth);
    benchmark(&sparse, &[Method::Ros34pw2, Method::TrBdf2]);
}
