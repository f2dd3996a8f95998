"""Actuator identification from test-bench data: the paper's method as a tool.

``python -m validation identify --ramps FILE.csv [...] [--steps FILE.csv ...]
--out PARAMS.json [--plot DIR]`` fits the actuator model of
:mod:`validation.models.actuator` to measurements and writes a parameter set the FMU
loads (the starting set, by default the shipped baseline, with the identified
keys replaced), a text report (``PARAMS.report.txt``), the same as data
(``PARAMS.fit.json``: estimates, 95 % intervals, fit quality) and, with
``--plot``, the figures laid out like the paper's Figs. 5-7 and 9.

Data: CSV files whose header names each column with its unit in brackets:
``time [s]``, ``speed [rpm]``, ``u_wg [%]``, ``p_ac``, ``p_bc``, ``p_wg`` (in
``[Pa]``, ``[kPa]`` or ``[bar]``), ``x_wg [%]``; other columns are ignored.
Row k holds the outputs sampled at t_k and the duty cycle applied from t_k on.
Several speeds may share one file (each contiguous run of one speed is one
experiment) or come in several files.

- Ramps (wide-open throttle, u_wg slowly through its whole range), for
  eq. 4: u_min, u_max and the curvature κ by least squares with both continuity
  constraints built in (the shape G(s) = (1 + κ)·s - κ·s² is 0 at u_min and 1
  at u_max by construction), with 95 % confidence intervals; eq. 1: k and p0 per
  speed, then in the model's speed form (k constant, p0 = p0_ref + slope·(N_c -
  N_lo), N_c = clamp(N, N_lo, N_hi) with the breakpoints of the starting set);
  eqs. 2-3: the oscillation amplitude A, which only the region near closing
  (|x̄| < A) shows.
- Steps (u_wg steps from a steady state), for eq. 6: β and T by least squares of
  the model's position response on the measured one, driven by the identified
  static chain (without position data: of the FMU's boost on the measured boost).
  Then eqs. 1-3 are refitted on the ramps with eq. 6 applied (the ramp's finite
  rate modelled, not a bias), and eq. 6 once more. Ramps faster than quasi-static
  in position are then fitted too, up to the rate that this lag model covers
  (:func:`lag_model_limit`, about 15 %/s) and with a warning beyond it.

Bad data stops the tool with one line naming the problem (:class:`DataError`):
a missing column, an unknown unit, non-finite values, a speed where the
wastegate never opens, a ramp faster than the tool can fit (p_wg faster than
quasi-static, or the position faster than quasi-static without steps), data that does not reach
u_min or u_max, a step file without a step or not starting at rest.

The modules, in the order the command goes through them: :mod:`.run` (:func:`.run.run`,
the command's top), :mod:`.data` (reading the CSV files), :mod:`.identification` (the
fits in turn), one module per fit: :mod:`.eq4`, :mod:`.static` (eqs. 1-3),
:mod:`.dynamics` (eq. 6), what they share: :mod:`.rates` (a ramp's rates against the
quasi-static and lag-model limits), :mod:`.limits`, :mod:`.stats`; then :mod:`.report`
and :mod:`.figures`.
"""

from .data import DataError, Measurement, load, read_csv
from .dynamics import DynFit, fit_dynamics, fit_dynamics_boost
from .eq4 import Eq4Fit, fit_eq4
from .figures import plot
from .identification import Identification, identify
from .report import estimates, fit_summary, report_text
from .run import repo_baseline, run
from .static import StaticFit, fit_static, fit_static_global

__all__ = [
    "DataError",
    "DynFit",
    "Eq4Fit",
    "Identification",
    "Measurement",
    "StaticFit",
    "estimates",
    "fit_dynamics",
    "fit_dynamics_boost",
    "fit_eq4",
    "fit_static",
    "fit_static_global",
    "fit_summary",
    "identify",
    "load",
    "plot",
    "read_csv",
    "repo_baseline",
    "report_text",
    "run",
]
