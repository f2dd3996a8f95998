"""The ``identify`` command (:func:`run`): measurements in, the parameter set the FMU
loads, its report, its fit summary and the figures out.
"""

from __future__ import annotations

import json
from pathlib import Path

from ...core.fmu import repo_root
from .data import RAMP_COLUMNS, DataError, load
from .figures import plot
from .identification import Identification, identify
from .report import fit_summary, report_text


def repo_baseline() -> Path | None:
    """The shipped baseline set in this repository, wherever the engine crate keeps it."""
    root = repo_root()
    for rel in ("fmu-src/engine/resources/baseline.json",):
        if (root / rel).is_file():
            return root / rel
    return None


def run(
    ramps: list[str],
    steps: list[str],
    out: Path,
    plot_dir: Path | None = None,
    base_path: Path | None = None,
    fmu: Path | None = None,
    progress=None,
) -> Identification:
    """The command: identify, write PARAMS.json and PARAMS.report.txt (and plots);
    ``progress(stage)`` is told each stage."""
    progress = progress or (lambda stage: None)
    base_path = base_path or repo_baseline()
    if base_path is None or not Path(base_path).is_file():
        raise DataError(f"starting parameter set not found ({base_path}); give --base FILE.json")
    base = json.loads(Path(base_path).read_text())
    r = identify(ramps, steps, base, fmu, progress)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(r.params, indent=2) + "\n")
    text = report_text(r)
    out.with_suffix(".report.txt").write_text(text)
    out.with_suffix(".fit.json").write_text(json.dumps(fit_summary(r), indent=2) + "\n")
    if plot_dir is not None:
        progress("plots")
        plot(r, load(ramps, RAMP_COLUMNS), Path(plot_dir))
    return r
