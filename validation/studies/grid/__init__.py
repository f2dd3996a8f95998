"""The step grid of the boost controllers, run in parallel through dask.distributed.

Grid: WOT, 2000-5500 rpm every 250 rpm; reference levels every 10 kPa inside
:func:`validation.tuning.tables_calibration.reference_band` (150-200 kPa and the reachable range;
the whole reachable range near 2000 rpm, with levels every 5 kPa), plus the
band's ends; every step of 10-40 kPa between two levels, up and down. Each
step runs 1 s before and 6 s after the reference step.

Both controllers run the same grid: ``two_dof`` (BoostController.fmu on the tables JSON,
:class:`validation.control.controller_fmu.TwoDofController`) and ``paper_pid`` (the paper's: :class:`validation.control.pid.BoostPID`
with the calibrated lambda(N), tau_f(N) of :mod:`validation.tuning.lambda_schedule`).

Robustness rows (both controllers, 2500-5500 rpm every 500 rpm, steps 150->180,
170->200, 200->170, 180->150 where reachable): the feedforward 10 % high / low at
the target (right at the start, as in P12); tuned on ``baseline`` and run on the
``big_turbo`` plant (started at its own steady state of the initial reference);
0.5 kPa white noise on the measured p_ac (a step under noise: the metrics are of
the true p_ac; the standard deviation of u_wg over the last 3 s is reported).

Noise rows (both controllers, every grid speed): steady references at the ends and
the middle of the reference band (:func:`validation.tuning.tables_calibration.noise_refs`), white noise of
0.5 kPa (``noise_steady``) and 1 kPa (``noise_1kpa``) on the measured p_ac, 8 s; the
standard deviations of u_wg and of the true p_ac over the last 5 s.

Targets (:func:`validation.tuning.step_targets.targets`): at 2500-5500 rpm overshoot <= 1.5 kPa, within +-1 kPa
<= 1.2 s after the step and staying, no oscillation beyond +-1 kPa, |error| <=
0.2 kPa 5 s after the step; at 2000-2250 rpm (spool-limited) overshoot <= 1 kPa,
no oscillation, within +-1 kPa by the full-effort time (u_wg = 100 % from the
step on) + 0.5 s; robust: feedforward +-10 % overshoot <= 5 kPa and within
+-1 kPa <= 1.5 s, big_turbo overshoot <= 3 kPa and no oscillation; a step under
0.5 kPa of noise: overshoot <= 1.5 kPa and within +-1 kPa <= 1.5 s (true p_ac); the
noise rows: the limits of :func:`validation.tuning.step_targets.noise_limits`. "No oscillation"
is ``swings == 0`` (:func:`validation.control.loop.step_metrics`): after the overshoot, which
its own target bounds, no excursion beyond +-1 kPa.

The tasks carry what they read (:func:`.cluster.shipment`): the FMUs' bytes (the engine's
and BoostController.fmu), the controller tables and the paper controller's design and
calibration, computed on the client. A worker needs the installed ``validation`` package
and nothing of the client's files; it unpacks a shipment once (:func:`.worker.unpack`,
keyed by its content hash), loads the FMU once (:func:`.worker.thread_runner`) and re-uses
both for all its tasks. ``--local`` runs the same tasks on the same shipment in this
process.

The modules, in the order a run goes through them: :mod:`.run` (:func:`.run.run_grid`: the
command's top), :mod:`.tasks` (the tasks and one task's run), :mod:`.cluster` (the
shipment and the run on dask, the client's side), :mod:`.worker` (what a process running
tasks holds: its FMU runners, tables, designs and unpacked shipments), then
:mod:`.summary` (the worst cases, report.md's lines) and :mod:`.figures` (the heat map).
"""

from .cluster import shipment
from .figures import heatmap
from .run import run_grid
from .summary import LEGEND, summary, summary_markdown
from .tasks import run_task, tasks

__all__ = [
    "LEGEND",
    "heatmap",
    "run_grid",
    "run_task",
    "shipment",
    "summary",
    "summary_markdown",
    "tasks",
]
