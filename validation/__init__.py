"""validation: the WastegateEngine FMU through fmpy, an external boost controller
built the paper's way (Thomasson et al., IFAC 2009), and the paper's experiments
P1-P14.

Run it
------
``python -m validation``            all experiments -> validation/out/ (PNGs, report.md, report.json)
``python -m validation step --speed 2500 --from 150 --to 180 [--lambda 2] [--json]``
``python -m validation calibrate``  the 2-DOF controller's tables -> one JSON (``--controller paper_pid``: lambda(N))
``python -m validation grid``       both controllers over the step grid (dask)
The FMU path: ``--fmu PATH``, or ``$WASTEGATE_FMU``, else ``<repo>/target/fmu/WastegateEngine.fmu``.

Units: pressures in kPa everywhere in this package (the FMU's Pa are converted
once, in :mod:`validation.core.fmu`), duty cycles and positions in %, speed in rpm,
time in s. Controller gains: Kp [%/kPa], Ki [%/(kPa s)], Kd [% s/kPa].

Reusing the tuning method on your own engine FMU
------------------------------------------------
Your FMU needs inputs ``u_wg`` [%] (higher = more boost), ``throttle`` [%],
``speed`` [rpm], an output ``p_ac`` [Pa], and should start at the steady state
of its start inputs (otherwise run it to steady state in
:meth:`~validation.core.fmu.FmuRunner.reset`). Then::

    from validation.core.fmu import FmuRunner
    from validation.tuning.design import Design
    from validation.tuning.lambda_schedule import calibrate
    from validation.control.loop import run_step

    runner = FmuRunner("MyEngine.fmu")
    design = Design(runner, speeds=(2000, 3000, 4000, 5000))
    ff = design.feedforward           # 1. u_ff(p_ref, N) from stationary runs (speed x duty grid)
    fits = design.fits()              # 2. eq. 7 per speed from open-loop u_wg steps (K, zeta, T, R^2, RMS)
    ctl = design.controller(lam=2.0)  # 3. IMC gains (eq. 8) scheduled over speed + the Sec. 3.2 PID
    metrics, trace = run_step(runner, ctl, 3000, 150, 180)   # 4. try a reference step
    cal = calibrate(design)           # 5. lambda(N): <= 5 kPa overshoot, fastest rise; verified on a grid
    ctl = design.controller()         #    now uses the calibrated lambda(N) (and tau_f(N))

Step 5 first tries lambda alone (the paper's knob). Where the plant itself
overshoots after the feedforward jump (underdamped, zeta ~ 0.45 here above
3000 rpm), no lambda can reach the target, and ``calibrate`` adds a first-order
low-pass on the feedforward (tau_f) and re-chooses lambda; every step of a 10 kPa
reference grid (10/20/30 kPa, up and down) is then run, and failing steps are fed
back into the choice.

Every piece also works without an FMU: :class:`~validation.models.feedforward.FeedforwardMap`
from your own stationary measurements, :func:`~validation.models.step_model.fit_step`
on a logged step, :func:`~validation.control.imc.imc_gains` / :class:`~validation.control.imc.GainSchedule`,
and :class:`~validation.control.pid.BoostPID` (``update(r, y, speed) -> u``) in your own loop.
Designs are cached in ``validation/out/cache`` keyed by the FMU's GUID, file digest and parameters.

Layers (each subpackage imports only those before it; ``__main__``, the CLI, sits on top;
``tests/test_layout.py`` checks it): :mod:`validation.core` (the FMU runner, progress,
plots, the report's records) -> :mod:`validation.models` (actuator, feedforward map, eq. 7
step model, bench-data identification, synthetic data) -> :mod:`validation.control` (IMC,
the paper's PID, BoostController.fmu, the closed loop) -> :mod:`validation.tuning` (the
design chain + cache, lambda(N), the grid's targets, the two-degree-of-freedom tables) ->
:mod:`validation.studies` (P1-P14, the grid, the system co-simulations, the linear model).
"""

__all__ = ["core", "models", "control", "tuning", "studies"]
