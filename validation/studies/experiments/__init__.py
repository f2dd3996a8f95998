"""The paper's experiments P1-P14 on the FMU.

Each ``pN(ctx)`` runs one experiment of ``docs/validation.md`` §5 and returns a
result dict: ``id``, ``figure`` (the paper's figure/section), ``paper`` (what the
paper reports), ``ours`` (what the FMU gives), ``checks`` (name -> bool),
``passed``, ``metrics`` (numbers) and ``plot`` (PNG path). All closed-loop
experiments use :func:`validation.control.loop.run_step`; all plots use
:func:`validation.core.plots.figure`.

Nominal controller: the paper's way of tuning, i.e. lambda chosen per speed so
that a 30 kPa step overshoots at most 5 kPa with the fastest rise
(:func:`validation.tuning.lambda_schedule.choose_lambda`; the paper's design target), with the
gain schedule identified on the FMU. ``Context(nominal_lambda=2.0)`` uses the
paper's starting point lambda = 2 s instead.

The modules: :mod:`.run` (the experiments by id and :func:`.run.run_all`: the command's
top), :mod:`.context` (what they share), then one module per part of the paper:
:mod:`.actuator` (P1-P4), :mod:`.plant` (P5-P6), :mod:`.controller` (P7-P8),
:mod:`.closed_loop` (P9-P14), :mod:`.beyond` (COSIM, LIN).
"""

from .context import Context
from .run import EXPERIMENTS, closed_loop_picture, run_all

__all__ = ["EXPERIMENTS", "Context", "closed_loop_picture", "run_all"]
