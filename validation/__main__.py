"""Command line: ``python -m validation [all|step|calibrate|grid|container] ...``.

- ``python -m validation`` (or ``all``): run P1-P14 and COSIM (P10, P11 with
  BoostController.fmu in libcosim beside the Python loop), write validation/out/ (PNG
  per experiment, report.md, report.json), then the λ(N) calibration over the
  speed grid (beyond the paper; ``--no-calibrate`` skips it).
- ``python -m validation step --speed RPM --from KPA --to KPA [--lambda L]
  [--ff-error F] [--params baseline|big_turbo] [--json] [--plot FILE]``: one
  closed-loop reference step, printed as one JSON object.
- ``python -m validation step ... --controller two_dof|paper_pid``: the
  two-degree-of-freedom controller (default; tables ``--tables FILE``) or the paper's
  PID (default with ``--lambda``).
- ``python -m validation calibrate [--out FILE] [--controller-fmu FILE]``: the
  two-degree-of-freedom controller's tables from the FMU, one JSON file (and a
  BoostController.fmu that ships them); ``--controller paper_pid``: choose the paper
  PID's λ(N) at 1500-5500 rpm and verify it on the step grid.
- ``python -m validation grid [--speeds ...] [--json] [--scheduler ADDRESS]``: both
  controllers over the step grid and the robustness rows, through dask.distributed.
- ``python -m validation container [--ssp FILE] [--out FILE]``: the system
  target/fmu/BoostLoop.ssp as one container FMU (target/fmu/BoostLoop.fmu) that
  single-FMU importers (fmpy) run.
- ``python -m validation linearize --speed RPM --u-wg PCT [--throttle PCT] [--json]
  [--plot FILE]``: the linear model (A, B, C, D, poles, DC gain, u_wg -> p_ac transfer
  function, eq. 7 reduction) at a steady state, checked against the FMU
  (:mod:`validation.studies.linearize`).
- ``python -m validation synth-data --out DIR [--noise LEVEL] [--seed N]``:
  test-bench-like actuator data from the FMU with known true parameters
  (:mod:`validation.models.synth`).
- ``python -m validation identify --ramps FILE.csv [...] [--steps FILE.csv ...]
  --out PARAMS.json [--plot DIR]``: the actuator parameters from measurements
  (:mod:`validation.models.identify`).

Exit status: 0 = done (all passed for ``all``), 1 = some experiment failed,
2 = usage error / missing FMU / speed outside the envelope.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

from .control import CONTROLLERS, PAPER_PID, TWO_DOF
from .control.controller_fmu import (
    DEFAULT_TABLES,
    TwoDofController,
    save_tables,
    write_controller_fmu,
)
from .control.loop import run_step
from .core.fmu import BIG_TURBO, FmuMissing, FmuRunner, default_fmu_path, repo_root, speed_envelope
from .core.plots import figure, trace_panels
from .core.progress import Progress, wanted
from .core.report import json_safe, write_report
from .models.identify.data import DataError
from .models.identify.run import run
from .models.synth import generate
from .studies.cosim.container import build_container
from .studies.cosim.system import SystemMissing
from .studies.experiments.context import Context
from .studies.experiments.run import EXPERIMENTS, closed_loop_picture, run_all
from .studies.grid.figures import heatmap
from .studies.grid.run import run_grid
from .studies.grid.summary import LEGEND, summary, summary_markdown
from .studies.linearize import bode_plot, check, linearize
from .tuning.design import MIN_AUTHORITY, OUT_DIR, Design, NoAuthority, OutsideEnvelope, check_speed
from .tuning.lambda_schedule import CAL_SPEEDS, calibrate, choose_pair
from .tuning.step_targets import GRID_SPEEDS, steady_duty
from .tuning.tables_calibration import calibrate_tables

#: The command run when the first argument names none (its options may follow).
DEFAULT_COMMAND = "all"

#: The README's picture in the output folder (scripts/main.sh copies it to docs/images/).
PICTURE = "closed-loop-step.png"


def _runner(path):
    return FmuRunner(path or default_fmu_path())


def _plant(a, base=None):
    """The runner of the engine FMU ``--params`` names: ``--fmu``'s (``baseline``) or the
    FMU of that set beside it (:meth:`~validation.core.fmu.FmuRunner.sibling`)."""
    base = base or _runner(a.fmu)
    return base if a.params == "baseline" else base.sibling(a.params)


def _cal_line(r):
    if r.get("no_authority"):
        return f"{r['speed']:.0f} rpm: no control authority ({r['note']})"
    g = r.get("grid", {})
    lo = r["lambda_only"]
    pre = (
        ""
        if r["ff_tau"] == 0
        else f"λ alone: best {lo['overshoot_kpa']:.1f} kPa (λ = {lo['lambda']:.2g}) -> with ff low-pass "
        f"τ_f = {r['ff_tau']:.2g} s: "
    )
    return (
        f"{r['speed']:.0f} rpm: {pre}λ = {r['lambda']:.2f} s, design step {r['design_step'][0]:.0f}->"
        f"{r['design_step'][1]:.0f} kPa overshoot {r['metrics']['overshoot_kpa']:.1f} kPa, rise "
        f"{r['metrics']['rise_time_s']:.2f} s; grid {g.get('n', 0)} steps, worst overshoot "
        f"{g.get('worst_overshoot_kpa', 0):.1f} kPa, max {g.get('max_oscillations', 0)} osc."
    )


def cmd_all(a):
    t0 = time.time()
    runner = _runner(a.fmu)
    out = Path(a.out)
    nominal = a.nominal_lambda if a.nominal_lambda == "calibrated" else float(a.nominal_lambda)
    ctx = Context(runner, out_dir=out, cache=not a.no_cache, nominal_lambda=nominal)
    ids = [i.upper() for i in a.only] if a.only else list(EXPERIMENTS)
    bad = [i for i in ids if i not in EXPERIMENTS]
    if bad:
        print(f"error: unknown experiment(s) {bad}", file=sys.stderr)
        return 2
    print(f"FMU {runner.path} (GUID {runner.guid}, sha {runner.digest})")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = run_all(ctx, ids)
        cal = None
        if not a.no_calibrate:
            t1 = time.time()
            cal = (
                ctx.base.calibration
                if (ctx.base.calibration and not a.recalibrate)
                else calibrate(ctx.base, progress=lambda r: print(f"  C  {_cal_line(r)}"))
            )
            print(
                f"  C  calibration {'PASS' if cal['passed'] else 'FAIL'} ({time.time() - t1:.1f} s)"
            )
    if not a.only:
        print(f"  wrote {closed_loop_picture(ctx, out / PICTURE)} (the README's picture)")
    grid = None if a.no_grid else _grid_for_report(runner, out)
    wall = time.time() - t0
    header = {
        "FMU": str(runner.path),
        "GUID": runner.guid,
        "FMU sha256[:16]": runner.digest,
        "nominal λ": (
            "per speed, chosen like the paper's design target: the smallest λ with "
            "≤ 5 kPa overshoot and ≤ 1 oscillation on a 30 kPa step (lambda_schedule.choose_lambda), "
            "or, where no λ of 0.25-8 s meets it, the λ with the least overshoot"
            if ctx.nominal_lambda == "calibrated"
            else f"{ctx.nominal_lambda} s at every speed"
        ),
        "controller": "IMC-PID (eq. 8), Ts = 10 ms, D on -y low-pass 20 rad/s, conditional "
        "integration, feedforward from stationary FMU runs",
        "wall time": f"{wall:.1f} s",
        "FMU steps": runner.n_steps,
    }
    md, js = write_report(results, out, header, cal, grid)
    n_pass = sum(r["passed"] for r in results.values())
    print(f"{n_pass}/{len(results)} experiments pass; wrote {md} and {js} ({wall:.1f} s)")
    runner.close()
    return 0 if n_pass == len(results) and (cal is None or cal["passed"]) else 1


def _no_authority_two_dof(speed, ctl):
    """NoAuthority below the two-degree-of-freedom controller's tables (2000 rpm) or where
    u_wg moves < 10 kPa."""
    first = ctl.schedule_speeds()[0]
    lo, hi = ctl.boost_range(speed)
    if speed < first - 1e-9 or hi - lo < MIN_AUTHORITY:
        raise NoAuthority(
            f"no boost control authority at {speed:g} rpm: below "
            f"{first:g} rpm the wastegate stays shut at any u_wg and the boost "
            f"cannot be controlled (the two-degree-of-freedom controller's tables start at {first:g} rpm)"
        )


def cmd_step_two_dof(a):
    """``step --controller two_dof``: the two-degree-of-freedom controller on its JSON tables."""

    check_speed(a.speed, speed_envelope(a.fmu))
    ctl = TwoDofController(
        a.tables or DEFAULT_TABLES, ff_error=a.ff_error, ff_error_band=(a.r0, a.r1)
    )
    _no_authority_two_dof(a.speed, ctl)
    runner = _plant(a)
    u_init = None
    if (
        a.params != "baseline"
    ):  # the tables are the baseline's: start at the plant's own steady state
        u_init = steady_duty(runner, a.speed, a.r0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        met, tr = run_step(
            runner,
            ctl,
            a.speed,
            a.r0,
            a.r1,
            t_pre=1.0,
            t_post=a.t_post,
            u_init=u_init,
        )
    Kp, Ki, Kd, tau = ctl.gains_at(a.speed)
    lo, hi = ctl.boost_range(a.speed)
    clamped = [ctl.clamp_ref(a.r0, a.speed), ctl.clamp_ref(a.r1, a.speed)]
    by = [round(r - c, 6) for r, c in zip((a.r0, a.r1), clamped)]
    notes = [
        f"reference {r:g} kPa is outside what u_wg can reach at {a.speed:g} rpm (steady boost "
        f"{lo:.1f}-{hi:.1f} kPa, less the tables' margins): the controller tracks {c:.1f} kPa, "
        f"clamped by {b:+.1f} kPa"
        for r, c, b in zip((a.r0, a.r1), clamped, by)
        if b != 0.0
    ]
    out = dict(met)
    out.update(
        {
            "controller": TWO_DOF,
            "speed_rpm": a.speed,
            "from_kpa": a.r0,
            "to_kpa": a.r1,
            "params": a.params,
            "ff_error": a.ff_error,
            "gains": {"Kp": Kp, "Ki": Ki, "Kd": Kd, "lambda": ctl.lam_at(a.speed)},
            "tau_ref_s": tau,
            "tables": str(a.tables or DEFAULT_TABLES.relative_to(repo_root())),
            "reachable_kpa": [lo, hi],
            "reference_clamped_kpa": clamped,
            "reference_clamped_by_kpa": by,
            "warnings": notes + sorted({str(w.message) for w in caught}),
        }
    )
    if a.plot:
        figure(
            a.plot,
            f"two-degree-of-freedom controller: step {a.r0:g} -> {a.r1:g} kPa at {a.speed:g} rpm",
            trace_panels([("", tr)], ("p_ac", "u_wg", "x_wg", "p_wg"), t_shift=1.0),
        )
    print(json.dumps(out, indent=None if a.json else 1, ensure_ascii=False))
    if not a.json:
        for n in notes:
            print(f"warning: {n}", file=sys.stderr)
    runner.close()
    return 0


def _grid_for_report(runner, out):
    """Both controllers over the step grid (dask, local cluster) for report.md."""

    t1 = time.time()
    rows, wall = run_grid(runner.path, DEFAULT_TABLES)
    summ = summary(rows)
    heatmap(rows, Path(out) / "grid.png")
    two_dof = [r["pass"] for r in rows if r["controller"] == TWO_DOF]
    print(
        f"  G  grid: two-degree-of-freedom controller {sum(two_dof)}/{len(two_dof)} steps meet "
        f"the targets ({time.time() - t1:.1f} s)"
    )
    return {"lines": summary_markdown(summ, wall), "summary": summ, "legend": LEGEND}


def cmd_step(a):
    if a.controller is None:
        a.controller = PAPER_PID if a.lam is not None else TWO_DOF
    if a.controller == TWO_DOF:
        return cmd_step_two_dof(a)
    check_speed(a.speed, speed_envelope(a.fmu))
    runner = _plant(a)
    design = Design(runner, cache=not a.no_cache)
    if design.feedforward.authority(a.speed) < MIN_AUTHORITY:
        lo, hi = design.feedforward.boost_range(a.speed)
        raise NoAuthority(
            f"no boost control authority at {a.speed:g} rpm: steady p_ac is "
            f"{lo:.1f}-{hi:.1f} kPa over u_wg 0-100 %"
        )
    have_table = all(design.has_fit(s) for s in design.controllable_speeds())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        lam, ff_tau, tuning = a.lam, None, "λ given"
        if lam is None and design.calibration:
            tuning = "calibrated λ(N), τ_f(N) schedule"
        elif lam is None:  # no calibration yet: tune at this speed (design step, no grid check)
            key = f"pair@{a.speed:g}"
            if key not in design.extra:
                l_, t_, m_, ok_ = choose_pair(design, a.speed)
                design.extra[key] = {"lambda": l_, "ff_tau": t_, "met_target": ok_}
                design.save()
            lam, ff_tau = design.extra[key]["lambda"], design.extra[key]["ff_tau"]
            tuning = (
                f"tuned at {a.speed:g} rpm (≤ 5 kPa on a 30 kPa step: "
                f"{'met' if design.extra[key]['met_target'] else 'not met'})"
            )
        ctl = design.controller(
            lam=lam,
            ff_error=a.ff_error,
            ff_error_band=(a.r0, a.r1),
            speed=None if have_table else a.speed,
            ff_tau=ff_tau,
        )
        lo, hi = design.feedforward.boost_range(a.speed)
        met, tr = run_step(runner, ctl, a.speed, a.r0, a.r1, t_pre=1.0, t_post=a.t_post)
    g = ctl.gains_at(a.speed)
    out = dict(met)
    out.update(
        {
            "controller": PAPER_PID,
            "speed_rpm": a.speed,
            "from_kpa": a.r0,
            "to_kpa": a.r1,
            "params": a.params,
            "ff_error": a.ff_error,
            "gains": g.to_dict(),
            "tuning": tuning,
            "ff_tau_s": ctl.ff_tau(a.speed) if callable(ctl.ff_tau) else ctl.ff_tau,
            "schedule": "speed grid" if have_table else f"identified at {a.speed:g} rpm",
            "reachable_kpa": [lo, hi],
            "warnings": sorted({str(w.message) for w in caught}),
        }
    )
    if a.plot:
        figure(
            a.plot,
            f"step {a.r0:g} -> {a.r1:g} kPa at {a.speed:g} rpm, λ = {g.lam:g} s",
            trace_panels([("", tr)], ("p_ac", "u_wg", "x_wg", "p_wg"), t_shift=1.0),
        )
    print(json.dumps(out, indent=None if a.json else 1, ensure_ascii=False))
    runner.close()
    return 0


def cmd_calibrate_two_dof(a):
    """``calibrate --controller two_dof``: every table from the FMU -> one JSON file."""

    base = _runner(a.fmu)
    runner = _plant(a, base)
    # the big_turbo robustness cases of the baseline's tables (tuned on big_turbo: none)
    big_turbo = base.sibling(BIG_TURBO) if runner is base else None
    t0 = time.time()
    bar = Progress("calibrate", len(GRID_SPEEDS), enabled=wanted())

    def say(line):
        bar.close()
        print(line)
        bar.show()

    tables = calibrate_tables(runner, big_turbo=big_turbo, progress=say, tick=bar.advance)
    bar.close()
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_tables(tables, out)
    print(f"wrote {out} ({time.time() - t0:.1f} s)")
    runner.close()
    if a.controller_fmu:
        print(
            f"wrote {write_controller_fmu(tables, a.controller_fmu)} (BoostController.fmu "
            "with these tables)"
        )
    return 0


def cmd_grid(a):
    """``grid``: both controllers over the step grid (+ robustness rows) through dask."""

    speeds = tuple(float(s) for s in (a.speeds or GRID_SPEEDS))
    for s in speeds:
        check_speed(s, speed_envelope(a.fmu))

    tables = Path(a.tables) if a.tables else DEFAULT_TABLES
    probe = TwoDofController(tables)
    for s in speeds:
        _no_authority_two_dof(s, probe)
    fmu = str(a.fmu or default_fmu_path())
    if not Path(fmu).is_file():
        raise FmuMissing(f"FMU not found: {fmu} (build it, or set WASTEGATE_FMU / --fmu)")
    kinds = CONTROLLERS if a.controller == "both" else (a.controller,)
    rows, wall = run_grid(
        fmu,
        tables,
        speeds,
        kinds,
        robust=not a.no_robust,
        scheduler=a.scheduler,
        workers=a.workers,
        local=a.local,
        progress=wanted(a.json),
    )
    summ = summary(rows)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    png = heatmap(rows, out / "grid.png")
    payload = json_safe({"summary": summ, "rows": rows, "wall_s": wall, "tables": str(tables)})
    (out / "grid.json").write_text(json.dumps(payload, indent=1))
    if a.json:
        print(json.dumps(payload["summary"] | {"wall_s": wall}))
    else:
        print("\n".join(summary_markdown(summ, wall)))
        print(f"wrote {png} and {out / 'grid.json'}")
    return 0 if all(r["pass"] for r in rows if r["controller"] == TWO_DOF) else 1


def cmd_calibrate(a):
    if a.controller == TWO_DOF:
        return cmd_calibrate_two_dof(a)

    runner = _plant(a)
    design = Design(runner, cache=not a.no_cache)
    speeds = a.speeds or CAL_SPEEDS
    for s in speeds:
        check_speed(s, speed_envelope(a.fmu))
    bar = Progress("calibrate", len(speeds), enabled=wanted())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cal = calibrate(
            design,
            speeds,
            max_overshoot=a.max_overshoot,
            verify=not a.no_verify,
            progress=lambda r: (
                bar.close(),
                print(_cal_line(r)),
                bar.advance(f"{r['speed']:.0f} rpm"),
            ),
        )
        bar.close()
    print(f"calibration {'PASS' if cal['passed'] else 'FAIL'}; stored in {design.cache_file}")
    runner.close()
    return 0 if cal["passed"] else 1


def cmd_linearize(a):
    check_speed(a.speed, speed_envelope(a.fmu))
    path = str(a.fmu or default_fmu_path())
    lin = linearize(path, a.speed, a.u_wg, a.throttle)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check(lin, FmuRunner(path), lam=a.lam)
    if a.plot:
        bode_plot(lin, a.plot)
    d = lin.to_dict()
    if a.json:
        print(json.dumps(d, separators=(",", ":")))
        return 0
    c, e = d["checks"], d["eq7"]
    print(
        f"{a.speed:.0f} rpm, u_wg {a.u_wg:g} %, throttle {a.throttle:g} % "
        f"(Jacobian: {d['jacobian']})"
    )
    print("poles [1/s]: " + ", ".join(f"{p['re']:.3g}{p['im']:+.3g}j" for p in d["poles"]))
    den = d["tf_u_wg_p_ac"]["den"]
    print(
        f"u_wg -> p_ac: DC gain {d['dc_gain_kpa_per_pct']:.4g} kPa/% (map slope "
        f"{c['map_slope_kpa_per_pct']:.4g}, {100 * c['dc_gain_error_rel']:.2f} %); "
        f"transfer function of order {len(den) - 1}"
    )
    print(
        f"eq. 7 reduction: K {e['K']:.4g} kPa/%, T {e['T']:.4g} s, zeta {e['zeta']:.3g} "
        f"(step fit: T {c['eq7_step_fit']['T']:.4g} s, zeta {c['eq7_step_fit']['zeta']:.3g})"
    )
    print(
        f"+1 % step over 5 s: linear vs FMU max error {100 * c['step_max_error_rel']:.2f} % "
        f"of the amplitude {c['step_amplitude_kpa']:.3g} kPa"
    )
    for key, what in (("imc_linear", "linear model"), ("imc_step_fit", "step fit")):
        g = c[key]
        print(
            f"IMC PID (eq. 8, lambda {g['lambda']:g} s) from the {what}: Kp {g['Kp']:.4g} %/kPa, "
            f"Ki {g['Ki']:.4g} %/(kPa s), Kd {g['Kd']:.4g} % s/kPa"
        )
    print("A, B, C, D: --json")
    return 0


def cmd_synth(a):
    paths = generate(
        Path(a.fmu) if a.fmu else default_fmu_path(),
        Path(a.out),
        noise=a.noise,
        seed=a.seed,
        ramp_time=a.ramp_time,
    )
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0


def cmd_identify(a):
    bar = Progress("identify", enabled=wanted())
    r = run(
        a.ramps,
        a.steps or [],
        Path(a.out),
        Path(a.plot) if a.plot else None,
        Path(a.base) if a.base else None,
        Path(a.fmu) if a.fmu else default_fmu_path(),
        progress=bar.show,
    )
    bar.close()
    out = Path(a.out)
    print(out.with_suffix(".report.txt").read_text(), end="")
    print(
        f"wrote {out} ({len(r.identified)} identified keys), {out.with_suffix('.report.txt')}, "
        f"{out.with_suffix('.fit.json')}" + (f"; plots in {a.plot}" if a.plot else "")
    )
    return 0


def _non_negative(text: str) -> float:
    v = float(text)
    if not v >= 0.0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return v


def _add_identification_parsers(sub, common):
    """The identification tool's sub-commands (synth-data, identify)."""
    pg = sub.add_parser(
        "synth-data",
        parents=[common],
        help="synthetic actuator bench data from the FMU with known parameters",
    )
    pg.set_defaults(run=cmd_synth)
    pg.add_argument("--out", required=True, help="output directory")
    pg.add_argument(
        "--noise",
        type=_non_negative,
        default=1.0,
        help="sensor noise level: 1 = 0.5 kPa on pressures, 0.3 %%-points on x_wg",
    )
    pg.add_argument("--seed", type=int, default=0)
    pg.add_argument("--ramp-time", type=float, default=100.0, help="duration of each ramp [s]")
    pi = sub.add_parser(
        "identify",
        parents=[common],
        help="identify the actuator (eqs. 1-6) from bench data -> parameter JSON",
    )
    pi.set_defaults(run=cmd_identify)
    pi.add_argument(
        "--ramps", nargs="+", required=True, help="CSV files with the WOT duty-cycle ramps"
    )
    pi.add_argument("--steps", nargs="*", help="CSV files with duty-cycle steps (for beta, T)")
    pi.add_argument("--out", required=True, help="parameter JSON to write (report next to it)")
    pi.add_argument("--plot", help="directory for the figures (paper Figs. 5-7, 9)")
    pi.add_argument("--base", help="starting parameter set (default: the shipped baseline.json)")


def build_parser():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument(
        "--fmu",
        help="path of WastegateEngine.fmu (default $WASTEGATE_FMU or "
        "<repo>/target/fmu/WastegateEngine.fmu)",
    )
    common.add_argument("--no-cache", action="store_true", help="ignore the design cache")
    p = argparse.ArgumentParser(prog="python -m validation", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd")
    p.commands = sub.choices  # name -> parser, filled below: the one list of the commands
    pa = sub.add_parser("all", parents=[common], help="run P1-P14 (default)")
    pa.set_defaults(run=cmd_all)
    pa.add_argument("--only", nargs="*", help="experiment ids, e.g. P3 P10")
    pa.add_argument("--out", default=str(OUT_DIR))
    pa.add_argument(
        "--no-calibrate", action="store_true", help="skip the λ(N) calibration (beyond the paper)"
    )
    pa.add_argument("--recalibrate", action="store_true", help="ignore a cached calibration")
    pa.add_argument("--no-grid", action="store_true", help="skip the step grid of both controllers")
    pa.add_argument(
        "--nominal-lambda",
        default="calibrated",
        help="λ [s] of the nominal controller, or 'calibrated' (default: per speed)",
    )
    ps = sub.add_parser("step", parents=[common], help="one closed-loop reference step")
    ps.set_defaults(run=cmd_step)
    ps.add_argument("--speed", type=float, required=True, help="engine speed [rpm]")
    ps.add_argument("--from", dest="r0", type=float, required=True, help="initial reference [kPa]")
    ps.add_argument("--to", dest="r1", type=float, required=True, help="final reference [kPa]")
    ps.add_argument(
        "--lambda",
        dest="lam",
        type=float,
        default=None,
        help="IMC λ [s] (default: the calibrated λ(N) if a calibration is cached, "
        "else λ (and τ_f) tuned at this speed for ≤ 5 kPa on a 30 kPa step)",
    )
    ps.add_argument(
        "--ff-error", type=float, default=0.0, help="relative feedforward error, e.g. -0.13"
    )
    ps.add_argument("--params", choices=("baseline", "big_turbo"), default="baseline")
    ps.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default=None,
        help=f"{TWO_DOF}: the 2-DOF controller on its JSON tables (default); {PAPER_PID}: the "
        "paper's PID (the default when --lambda is given)",
    )
    ps.add_argument(
        "--tables",
        help="controller tables JSON (default fmu-src/controller/resources/controller-baseline.json)",
    )
    ps.add_argument("--t-post", type=float, default=6.0, help="time after the step [s]")
    ps.add_argument("--json", action="store_true", help="compact one-line JSON")
    ps.add_argument("--plot", help="write a PNG of the step")
    pc = sub.add_parser(
        "calibrate", parents=[common], help="choose λ(N) per speed, verify on the step grid"
    )
    pc.set_defaults(run=cmd_calibrate)
    pc.add_argument("--speeds", type=float, nargs="*")
    pc.add_argument("--params", choices=("baseline", "big_turbo"), default="baseline")
    pc.add_argument("--max-overshoot", type=float, default=5.0)
    pc.add_argument("--no-verify", action="store_true")
    pc.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default=TWO_DOF,
        help=f"{TWO_DOF}: write the 2-DOF controller's tables JSON (default); {PAPER_PID}: "
        "choose the paper PID's λ(N)",
    )
    pc.add_argument(
        "--out",
        default=str(OUT_DIR / "controller.json"),
        help=f"tables JSON written by --controller {TWO_DOF}",
    )
    pc.add_argument(
        "--controller-fmu",
        metavar="FILE",
        help="also write FILE: BoostController.fmu with these tables "
        "(the built one, $BOOST_CONTROLLER_FMU, with its tables replaced)",
    )
    pl = sub.add_parser(
        "linearize",
        parents=[common],
        help="linear model A, B, C, D at a steady state, checked against the FMU",
    )
    pl.set_defaults(run=cmd_linearize)
    pl.add_argument("--speed", type=float, required=True, help="engine speed [rpm]")
    pl.add_argument("--u-wg", dest="u_wg", type=float, required=True, help="duty cycle [%%]")
    pl.add_argument("--throttle", type=float, default=100.0, help="throttle [%%] (default 100)")
    pl.add_argument("--json", action="store_true", help="everything as one JSON line")
    pl.add_argument("--plot", help="write the Bode plot of u_wg -> p_ac (PNG)")
    pl.add_argument(
        "--lambda",
        dest="lam",
        type=float,
        default=None,
        help="IMC λ [s] for the eq. 8 gains (default 2, the paper's)",
    )
    add_grid_parser(sub, common)
    _add_identification_parsers(sub, common)
    pk = sub.add_parser(
        "container", help="BoostLoop.ssp -> one container FMU (fmu-manipulation-toolbox)"
    )
    pk.set_defaults(run=cmd_container)
    pk.add_argument("--ssp", help="the system (default target/fmu/BoostLoop.ssp)")
    pk.add_argument("--out", help="the container FMU (default target/fmu/BoostLoop.fmu)")
    return p


def cmd_container(a):
    """``container``: the system as one FMU that single-FMU importers run."""

    try:
        out = build_container(a.out, a.ssp)
    except SystemMissing as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {out}")
    return 0


def add_grid_parser(sub, common):
    pg = sub.add_parser("grid", parents=[common], help="step grid of both controllers through dask")
    pg.set_defaults(run=cmd_grid)
    pg.add_argument(
        "--speeds", type=float, nargs="*", help="speeds [rpm] (default 2000-5500 every 250)"
    )
    pg.add_argument("--json", action="store_true", help="print the summary as one JSON line")
    pg.add_argument(
        "--scheduler", help="address of a running dask scheduler (default: a local cluster)"
    )
    pg.add_argument(
        "--workers", type=int, help="local cluster workers (default: the machine's cores)"
    )
    pg.add_argument("--local", action="store_true", help="run in this process, without dask")
    pg.add_argument("--controller", choices=("both", *CONTROLLERS), default="both")
    pg.add_argument(
        "--tables",
        help="controller tables JSON (default fmu-src/controller/resources/controller-baseline.json)",
    )
    pg.add_argument("--no-robust", action="store_true", help="skip the robustness rows")
    pg.add_argument("--out", default=str(OUT_DIR), help="directory for grid.png and grid.json")


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    p = build_parser()
    if not (argv and (argv[0] in p.commands or argv[0] in ("-h", "--help"))):
        argv = [DEFAULT_COMMAND] + argv
    a = p.parse_args(argv)
    try:
        return a.run(a)
    except (FmuMissing, OutsideEnvelope, NoAuthority, DataError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
