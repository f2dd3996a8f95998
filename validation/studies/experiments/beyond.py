"""The rows beyond the paper's figures: COSIM (P10 and P11 with BoostController.fmu in
libcosim beside the Python loop) and LIN (the FMU linearised at several speeds).
"""

from __future__ import annotations

from ...core.report import result
from ..cosim.row import experiment as cosim_experiment
from ..linearize import check, linearize


def cosim(ctx):
    """P10 and P11 with BoostController.fmu in libcosim beside the Python loop
    (:func:`validation.studies.cosim.row.experiment`)."""
    return cosim_experiment(ctx.out_dir, ctx.plots)


#: Operating points of the LIN row: WOT, u_wg 40 % (where the wastegate has authority).
LIN_SPEEDS = (2500.0, 3500.0, 4500.0, 5500.0)
LIN_U_WG = 40.0


def lin(ctx):
    """Beyond the paper: the FMU linearised by its exact directional derivatives
    (:mod:`validation.studies.linearize`) at several speeds; DC gain against the stationary
    map, the eq. 7 reduction against the step fit (P6), a +1 % step against the FMU,
    and the IMC gains of eq. 8 from both, side by side."""

    rows, checks = {}, {}
    for n in LIN_SPEEDS:
        lz = linearize(str(ctx.runner.path), n, LIN_U_WG)
        c = check(lz, ctx.runner)
        tag = f"{n:.0f}"
        rows[tag] = {"jacobian": lz.jacobian, **c}
        checks[f"{tag}: DC gain within 2 % of the map slope"] = c["dc_gain_error_rel"] <= 0.02
        checks[f"{tag}: +1 % step within 5 % of its amplitude over 5 s"] = (
            c["step_max_error_rel"] <= 0.05
        )
    ours = "; ".join(
        f"{k} rpm: K {v['eq7_linear']['K']:.2f} kPa/% (map {v['map_slope_kpa_per_pct']:.2f}), "
        f"T {v['eq7_linear']['T']:.3f} s / zeta {v['eq7_linear']['zeta']:.2f} "
        f"(step fit {v['eq7_step_fit']['T']:.3f} s / {v['eq7_step_fit']['zeta']:.2f}), "
        f"IMC Kp {v['imc_linear']['Kp']:.3g} vs {v['imc_step_fit']['Kp']:.3g} %/kPa, "
        f"step error {100 * v['step_max_error_rel']:.1f} %"
        for k, v in rows.items()
    )
    return result(
        "LIN",
        "beyond the paper",
        "eq. 7 / eq. 8 from the linearised FMU agree with the step identification",
        ours,
        checks,
        rows,
        None,
        note=f"u_wg {LIN_U_WG:g} %, WOT; Jacobian: {rows[f'{LIN_SPEEDS[0]:.0f}']['jacobian']}",
    )
