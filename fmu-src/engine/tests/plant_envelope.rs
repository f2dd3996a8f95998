//! Envelope: steady initialisation and simulation over the whole input range stay
//! finite and physical; envelope flags.

use wastegate_engine::plant::{steady, Inputs, Outputs, Parameters, Plant};

fn assert_physical(o: &Outputs, par: &Parameters, what: &str) {
    let vals = [
        o.p_ac, o.x_wg, o.p_wg, o.p_bc, o.p_ic, o.p_im, o.t_im, o.p_em, o.t_em, o.omega_tc, o.w_af,
        o.w_c, o.w_wg, o.tq_e, o.p_es, o.t_es, o.t_c, o.t_ic, o.t_af,
    ];
    assert!(
        vals.iter().all(|v| v.is_finite()),
        "{what}: non-finite output {o:?}"
    );
    for p in [o.p_ac, o.p_bc, o.p_ic, o.p_im, o.p_em, o.p_es, o.p_wg] {
        assert!(p > 0.0, "{what}: pressure {p}");
    }
    assert!((0.0..=100.0).contains(&o.x_wg), "{what}: x_wg {}", o.x_wg);
    assert!(
        o.t_em > par.t_amb && o.t_es > par.t_amb,
        "{what}: exhaust temperatures {} {}",
        o.t_em,
        o.t_es
    );
    assert!(
        (0.0..=par.omega_max).contains(&o.omega_tc),
        "{what}: omega {}",
        o.omega_tc
    );
}

const SPEEDS: [f64; 6] = [800.0, 1500.0, 2500.0, 4000.0, 5500.0, 6500.0];
const THROTTLES: [f64; 5] = [0.0, 10.0, 30.0, 60.0, 100.0];
const UWGS: [f64; 4] = [0.0, 30.0, 60.0, 100.0];

#[test]
fn plant_steady_init_over_envelope() {
    let par = Parameters::default();
    let mut worst_it = 0;
    let t0 = std::time::Instant::now();
    let mut count = 0;
    for &speed in &SPEEDS {
        for &throttle in &THROTTLES {
            for &u_wg in &UWGS {
                let u = Inputs {
                    u_wg,
                    throttle,
                    speed,
                };
                let direct = steady::solve(&par, &u);
                let mut plant = Plant::new(par.clone());
                let t1 = std::time::Instant::now();
                plant.initialize_steady(&u).unwrap();
                let ms = t1.elapsed().as_secs_f64() * 1e3;
                count += 1;
                assert!(steady::is_steady(&par, &u, plant.state()));
                let o = plant.outputs(&u);
                assert_physical(&o, &par, &format!("{u:?}"));
                let it = direct.map(|r| r.iterations as i64).unwrap_or(-1);
                worst_it = worst_it.max(it);
                println!("{speed} {throttle} {u_wg}: it {it} {ms:.1} ms p_im {:.1} p_c {:.1} w {:.0} env {:?}", o.p_im/1e3, o.p_ac/1e3, o.omega_tc, plant.envelope(&u));
            }
        }
    }
    println!(
        "worst iterations {worst_it}, {:.2} ms per init (debug)",
        t0.elapsed().as_secs_f64() * 1e3 / count as f64
    );
}

/// Small deterministic generator (64-bit LCG) for the random step sequence.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn check_envelope_flags(plant: &Plant, u: &Inputs) {
    let p = plant.params();
    let o = plant.outputs(u);
    let e = plant.envelope(u);
    assert_eq!(e.speed, u.speed < 1500.0 || u.speed > 6000.0);
    assert_eq!(e.p_im, o.p_im < 25e3 || o.p_im > 230e3);
    assert_eq!(e.omega_tc, o.omega_tc >= p.omega_max);
}

#[test]
fn plant_grid_steady_then_step_simulation() {
    let par = Parameters::default();
    let mut cases = vec![(3500.0, 50.0, 50.0), (2500.0, 20.0, 100.0)];
    for &speed in &[800.0, 6500.0] {
        for &throttle in &[0.0, 100.0] {
            for &u_wg in &[0.0, 100.0] {
                cases.push((speed, throttle, u_wg));
            }
        }
    }
    {
        {
            for &(speed, throttle, u_wg) in &cases {
                let u = Inputs {
                    u_wg,
                    throttle,
                    speed,
                };
                let mut plant = Plant::new(par.clone());
                plant.set_rtol(1e-4); // plausibility, not accuracy, is tested here
                plant.initialize_steady(&u).unwrap();
                // step to the opposite corner of u_wg and throttle, 1.5 s
                let v = Inputs {
                    u_wg: 100.0 - u_wg,
                    throttle: 100.0 - throttle,
                    speed,
                };
                for k in 0..15 {
                    plant.advance(&v, 0.1).unwrap();
                    assert_physical(&plant.outputs(&v), &par, &format!("{u:?} -> {v:?} at {k}"));
                    check_envelope_flags(&plant, &v);
                }
            }
        }
    }
}

#[test]
fn plant_random_step_sequence() {
    let par = Parameters::default();
    let mut rng = Lcg(20090101);
    let mut plant = Plant::new(par.clone());
    plant.set_rtol(1e-4); // plausibility, not accuracy, is tested here
    let u0 = Inputs {
        u_wg: 40.0,
        throttle: 100.0,
        speed: 3000.0,
    };
    plant.initialize_steady(&u0).unwrap();
    let hs = [1e-3, 1e-2, 0.1, 0.5];
    let mut flagged = [false; 2];
    for seg in 0..16 {
        let u = Inputs {
            u_wg: 100.0 * rng.next(),
            throttle: 100.0 * rng.next(),
            speed: 800.0 + 5700.0 * rng.next(),
        };
        let h = hs[(rng.next() * hs.len() as f64) as usize % hs.len()];
        let n = ((0.05 + 1.0 * rng.next()) / h).ceil() as usize;
        for _ in 0..n.min(100) {
            plant
                .advance(&u, h)
                .unwrap_or_else(|e| panic!("segment {seg} {u:?} h {h}: {e}"));
            assert_physical(&plant.outputs(&u), &par, &format!("segment {seg} {u:?}"));
            check_envelope_flags(&plant, &u);
            let e = plant.envelope(&u);
            flagged[0] |= e.speed;
            flagged[1] |= e.p_im;
        }
    }
    assert!(
        flagged[0] && flagged[1],
        "the sequence should leave the envelope: {flagged:?}"
    );
}

#[test]
fn plant_turbo_speed_clamp_and_flag() {
    // A low ω_max makes the closed-WG 4500 rpm WOT point run into the clamp.
    let par = Parameters {
        omega_max: 18000.0,
        ..Parameters::default()
    };
    let u = Inputs {
        u_wg: 100.0,
        throttle: 100.0,
        speed: 4500.0,
    };
    let mut plant = Plant::new(par.clone());
    plant.initialize_steady(&u).unwrap();
    assert_eq!(plant.state()[12], 18000.0);
    assert!(plant.envelope(&u).omega_tc);
    plant.advance(&u, 5.0).unwrap();
    assert!(plant.state()[12] <= 18000.0);
    assert_physical(&plant.outputs(&u), &par, "clamped");
    // relieving the turbine (WG open) leaves the bound
    let v = Inputs { u_wg: 0.0, ..u };
    plant.advance(&v, 2.0).unwrap();
    assert!(plant.state()[12] < 17000.0 && !plant.envelope(&v).omega_tc);
}
