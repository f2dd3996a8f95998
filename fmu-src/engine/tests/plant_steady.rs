//! Steady states at WOT (docs/validation.md §2.1).

use wastegate_engine::plant::{steady, Inputs, Parameters, Plant};

/// (N, u_wg, p_ic, p_c, p_em, x_wg, p_wg, ω_tc, Tq_e) from docs/validation.md §2.1 (kPa, %, rad/s, N·m).
/// One row of the table.
type Row = (f64, f64, f64, f64, f64, f64, f64, f64, f64);

const TABLE: [Row; 16] = [
    (
        2500.0, 12.5, 143.7, 146.8, 150.4, 19.3, 146.8, 10600.0, 258.0,
    ),
    (
        2500.0, 20.0, 149.3, 152.7, 154.9, 17.4, 145.6, 11150.0, 269.0,
    ),
    (
        2500.0, 30.0, 159.1, 162.7, 162.7, 14.7, 143.8, 12020.0, 287.0,
    ),
    (
        2500.0, 40.0, 172.5, 176.5, 173.8, 11.6, 141.8, 13090.0, 311.0,
    ),
    (
        2500.0, 44.0, 179.4, 183.6, 179.7, 10.3, 140.9, 13600.0, 324.0,
    ),
    (
        2500.0, 50.0, 192.5, 197.3, 191.8, 8.4, 139.6, 14510.0, 351.0,
    ),
    (
        2500.0, 60.0, 222.1, 227.9, 220.0, 3.6, 136.2, 16300.0, 405.0,
    ),
    (
        2500.0, 100.0, 240.0, 246.3, 237.8, 0.0, 96.5, 17230.0, 434.0,
    ),
    (
        4500.0, 12.5, 142.9, 152.3, 191.7, 52.9, 152.3, 12720.0, 235.0,
    ),
    (
        4500.0, 20.0, 148.9, 158.8, 199.9, 50.0, 150.4, 13360.0, 245.0,
    ),
    (
        4500.0, 30.0, 158.9, 169.7, 214.1, 45.6, 147.4, 14360.0, 262.0,
    ),
    (
        4500.0, 40.0, 172.3, 184.2, 233.8, 40.1, 143.7, 15600.0, 283.0,
    ),
    (
        4500.0, 44.0, 178.9, 191.4, 244.2, 37.5, 142.0, 16190.0, 294.0,
    ),
    (
        4500.0, 50.0, 190.5, 204.1, 264.2, 32.9, 138.9, 17200.0, 313.0,
    ),
    (
        4500.0, 60.0, 214.3, 230.5, 310.3, 22.1, 131.7, 19180.0, 351.0,
    ),
    (
        4500.0, 100.0, 258.0, 278.2, 405.0, 0.0, 85.9, 22160.0, 399.0,
    ),
];

#[test]
fn plant_spec_6_1_table() {
    let par = Parameters::default();
    let mut worst: f64 = 0.0;
    let mut worst_x: f64 = 0.0;
    for &(n, u_wg, p_ic, p_c, p_em, x_wg, p_wg, w_tc, tq) in &TABLE {
        let u = Inputs {
            u_wg,
            throttle: 100.0,
            speed: n,
        };
        let mut plant = Plant::new(par.clone());
        let r = steady::solve(&par, &u).expect("steady");
        plant.initialize_steady(&u).unwrap();
        let o = plant.outputs(&u);
        let rel = |a: f64, b: f64| (a - b) / b * 100.0;
        let d = [
            rel(o.p_ic / 1e3, p_ic),
            rel(o.p_ac / 1e3, p_c),
            rel(o.p_em / 1e3, p_em),
            rel(o.omega_tc, w_tc),
            rel(o.tq_e, tq),
        ];
        let dx = o.x_wg - x_wg;
        println!(
            "{n} {u_wg:5.1} | p_ic {:6.1} ({:+.2}%) p_c {:6.1} ({:+.2}%) p_em {:6.1} ({:+.2}%) x {:5.2} ({:+.2}) p_wg {:6.1}/{p_wg} w {:6.0} ({:+.2}%) tq {:5.1} ({:+.2}%) it {}",
            o.p_ic / 1e3, d[0], o.p_ac / 1e3, d[1], o.p_em / 1e3, d[2], o.x_wg, dx, o.p_wg / 1e3, o.omega_tc, d[3], o.tq_e, d[4], r.iterations
        );
        assert!(
            (o.p_wg / 1e3 - p_wg).abs() < 0.15,
            "p_wg {} vs {p_wg}",
            o.p_wg / 1e3
        );
        worst = d.iter().fold(worst, |a, b| a.max(b.abs()));
        worst_x = worst_x.max(dx.abs());
    }
    println!("worst {worst:.3} %  worst x_wg {worst_x:.3}");
    // docs/validation.md §2.1 asks for 1 %; the table is rounded to 3-4 digits (Tq_e to 1 N·m), and
    // this implementation matches it to the rounding, so guard at 0.3 %.
    assert!(worst < 0.3, "worst relative deviation {worst} %");
    assert!(worst_x < 0.1, "worst x_wg deviation {worst_x}");
}
