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
