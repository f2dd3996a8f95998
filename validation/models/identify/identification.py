"""The identification: the measurements through eqs. 4, 1-3 and 6 in turn
(:func:`identify`), to one :class:`Identification`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..actuator import Actuator
from .data import RAMP_COLUMNS, STEP_COLUMNS, DataError, is_uniform, load
from .dynamics import DynFit, fit_dynamics, fit_dynamics_boost
from .eq4 import Eq4Fit, fit_eq4
from .rates import RampRate, check_ramp_rate, lag_notes
from .static import StaticFit, fit_static, fit_static_global


@dataclass
class Identification:
    eq4: Eq4Fit
    static: StaticFit
    dyn: DynFit | None
    params: dict
    identified: list[str]
    warnings: list[str] = field(default_factory=list)  # data beyond what the model covers


def identify(
    ramp_files: list[str | Path],
    step_files: list[str | Path],
    base: dict,
    fmu: Path | None = None,
    progress=None,
) -> Identification:
    """The whole chain; ``base`` is the starting parameter set (JSON units). Steps
    without ``x_wg`` are fitted on boost through ``fmu`` (:func:`fit_dynamics_boost`).
    ``progress(stage)`` is told each stage."""
    progress = progress or (lambda stage: None)
    progress("reading the ramps")
    ramps = load(ramp_files, RAMP_COLUMNS)
    rates = [RampRate.of(m) for m in ramps]
    for r in rates:
        check_ramp_rate(r, lag_modelled=bool(step_files) and is_uniform(r.m))
    cat = {c: np.concatenate([m[c] for m in ramps]) for c in ("u_wg", "p_ac", "p_bc", "p_wg")}
    src = ", ".join(sorted({str(Path(m.source).name) for m in ramps}))
    progress("eq. 4 on the ramps")
    eq4 = fit_eq4(cat["u_wg"], cat["p_ac"], cat["p_bc"], cat["p_wg"], src)
    progress("eqs. 1-3 per speed")
    st = fit_static(ramps, float(base["n_p0_lo"]), float(base["n_p0_hi"]))
    act = Actuator.from_json(base)
    act.u_min, act.u_max, act.kappa = eq4.u_min, eq4.u_max, eq4.kappa
    act.k_wg, act.p0_ref, act.p0_slope, act.amp_a = st.k, st.p0_ref, st.p0_slope, st.amp
    keys = ["u_min", "u_max", "kappa", "k_wg", "p0_ref", "p0_slope", "amp_a"]
    params = dict(base)
    dyn, warns = None, []
    if step_files:
        steps = load(step_files, STEP_COLUMNS, ("x_wg",))
        by_position = all("x_wg" in m.data for m in steps)
        if not by_position and (fmu is None or not Path(fmu).is_file()):
            raise DataError(
                f"steps without x_wg are fitted on boost through the engine FMU, "
                f"which was not found ({fmu}); give --fmu"
            )

        def fit_eq6() -> DynFit:
            if by_position:
                return fit_dynamics(steps, act)
            static = act.to_json()
            return fit_dynamics_boost(
                steps, dict(params, **{k: static[k] for k in keys}), Path(fmu)
            )

        progress("eq. 6 on the steps" + ("" if by_position else " (through the FMU)"))
        dyn = fit_eq6()
        progress("eqs. 1-3 with the lag of eq. 6")
        # refine: eqs. 1-3 on the ramps with the identified eq. 6 applied (the ramp's
        # lead/lag is then modelled, not a bias), then eq. 6 again on the refined chain
        st = fit_static_global(
            ramps,
            st.per_speed,
            st.n_lo,
            st.n_hi,
            (dyn.beta, dyn.t_const),
            (st.k, st.p0_ref, st.p0_slope, st.amp),
        )
        act.k_wg, act.p0_ref, act.p0_slope, act.amp_a = st.k, st.p0_ref, st.p0_slope, st.amp
        if by_position:  # (the boost fit runs the FMU: once is enough)
            progress("eq. 6 on the refined chain")
            dyn = fit_eq6()
        act.beta_wg, act.t_wg = dyn.beta, dyn.t_const
        keys += ["beta_wg", "t_wg"]
        notes, warns = lag_notes(rates, dyn)
        st.notes += notes
    fitted = act.to_json()
    for k in keys:
        params[k] = fitted[k]
    return Identification(eq4, st, dyn, params, keys, warns)
