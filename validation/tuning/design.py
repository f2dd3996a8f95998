"""The controller design chain on one FMU: feedforward map -> identification ->
IMC gain schedule -> :class:`~validation.control.pid.BoostPID`, cached on disk.

:class:`Design` computes each piece once, lazily, and keeps it in
``validation/out/cache/design-<fmu sha>-<params>.json`` (keyed by the FMU's
GUID, a digest of the .fmu file and the parameters) so later runs and the test
suite re-use it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import warnings
from pathlib import Path

import numpy as np

from ..control.imc import DEFAULT_LAMBDA, GainSchedule
from ..control.pid import BoostPID
from ..core.fmu import speed_envelope
from ..models.feedforward import (
    DEFAULT_DUTIES,
    DEFAULT_SPEEDS,
    FeedforwardMap,
    FeedforwardWarning,
    stationary_grid,
)
from ..models.step_model import StepFit, identify_step_model

#: Where the validation writes (plots, report, the designs' cache): ``$VALIDATION_OUT`` if
#: set (the test suite's temporary folder, conftest.py), else ``validation/out``.
OUT_DIR = Path(os.environ.get("VALIDATION_OUT") or Path(__file__).resolve().parents[1] / "out")
CACHE_VERSION = 3

#: Boost band [kPa] of the identification step (the paper's operating range).
IDENT_BAND = (150.0, 180.0)


#: Minimum span of steady boost [kPa] over u_wg for a speed to be controllable.
MIN_AUTHORITY = 10.0


class NoAuthority(ValueError):
    """u_wg cannot move the boost at this speed (the wastegate stays shut)."""


class OutsideEnvelope(ValueError):
    """A speed outside the plant's validated envelope."""


def check_speed(speed: float, envelope: tuple[float, float]):
    """Raise :class:`OutsideEnvelope` unless ``speed`` [rpm] lies in ``envelope``
    (:func:`~validation.core.fmu.speed_envelope` of the FMU)."""
    lo, hi = envelope
    if not (lo <= speed <= hi):
        raise OutsideEnvelope(f"speed {speed:g} rpm outside the envelope {lo:g}-{hi:g} rpm")


def ident_step_duties(ffmap: FeedforwardMap, speed: float, band=IDENT_BAND):
    """The u_wg step [%] (u0, u1) moving p_ac across ``band`` [kPa], clipped to what the
    speed can reach (2 kPa above the minimum, 5 kPa below the maximum boost)."""
    lo, hi = ffmap.boost_range(speed)
    r0 = min(max(band[0], lo + 2.0), hi - 12.0)
    r1 = max(min(band[1], hi - 5.0), r0 + 10.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FeedforwardWarning)
        return round(ffmap(r0, speed), 2), round(ffmap(r1, speed), 2)


class Design:
    """Feedforward, identification and gain schedule of one FMU (+ parameters).

    Parameters
    ----------
    runner : :class:`~validation.core.fmu.FmuRunner` of the engine FMU (e.g.
        ``runner.sibling("big_turbo")`` for the bigger turbo).
    params : FMU parameters for every run (e.g. ``{"position_dynamics": False}``).
    speeds : speed grid [rpm] for the map and the identification.
    cache : use the JSON cache in ``validation/out/cache`` (True) or not.
    """

    def __init__(
        self,
        runner,
        params=None,
        speeds=DEFAULT_SPEEDS,
        duties=DEFAULT_DUTIES,
        cache=True,
        cache_dir: Path | None = None,
    ):
        self.runner = runner
        path = getattr(runner, "path", None)  # a stand-in plant without an FMU: no envelope
        self.envelope = speed_envelope(path) if path else (-math.inf, math.inf)
        self.params = dict(params or {})
        self.speeds = tuple(float(s) for s in speeds)
        self.duties = tuple(float(u) for u in duties)
        self._ff = None
        self._fits: dict = {}
        self._grid = None
        self.calibration: dict | None = None
        self.extra: dict = {}  # other cached results (e.g. lambda chosen at one speed)
        self.cache = cache
        key = json.dumps(
            {
                "guid": runner.guid,
                "digest": runner.digest,
                "params": self.params,
                "speeds": self.speeds,
                "duties": self.duties,
                "v": CACHE_VERSION,
            },
            sort_keys=True,
        )
        h = hashlib.sha256(key.encode()).hexdigest()[:12]
        self.cache_file = (cache_dir or OUT_DIR / "cache") / f"design-{runner.digest}-{h}.json"
        if cache and self.cache_file.is_file():
            self._load()

    # -- cache -----------------------------------------------------------
    def _load(self):
        self._apply(json.loads(self.cache_file.read_text()))

    def _apply(self, d: dict):
        """Take the pieces of :meth:`to_dict`'s ``d``."""
        if d.get("ff"):
            self._ff = FeedforwardMap.from_dict(d["ff"])
        if d.get("grid"):
            g = d["grid"]
            self._grid = {
                "speeds": np.array(g["speeds"]),
                "duties": np.array(g["duties"]),
                "out": {k: np.array(v) for k, v in g["out"].items()},
            }
        self._fits = {float(k): StepFit(**v) for k, v in d.get("fits", {}).items()}
        self.calibration = d.get("calibration")
        self.extra = d.get("extra", {})

    def to_dict(self) -> dict:
        """Every piece computed so far, as JSON values (the cache file's content)."""
        return {
            "guid": self.runner.guid,
            "digest": self.runner.digest,
            "params": self.params,
            "speeds": list(self.speeds),
            "duties": list(self.duties),
            "ff": self._ff.to_dict() if self._ff else None,
            "grid": None
            if self._grid is None
            else {
                "speeds": self._grid["speeds"].tolist(),
                "duties": self._grid["duties"].tolist(),
                "out": {k: v.tolist() for k, v in self._grid["out"].items()},
            },
            "fits": {str(k): v.to_dict() for k, v in self._fits.items()},
            "calibration": self.calibration,
            "extra": self.extra,
        }

    @classmethod
    def from_dict(cls, runner, d: dict) -> "Design":
        """The design of :meth:`to_dict`'s ``d`` on ``runner`` (the same FMU, checked by its
        digest), without the disk cache: how a dask worker that shares no files with the
        client gets the paper controller (:mod:`validation.studies.grid`)."""
        if d.get("digest") != runner.digest:
            raise ValueError(f"design of FMU {d.get('digest')} given for FMU {runner.digest}")
        design = cls(
            runner,
            d.get("params"),
            speeds=d.get("speeds", DEFAULT_SPEEDS),
            duties=d.get("duties", DEFAULT_DUTIES),
            cache=False,
        )
        design._apply(d)
        return design

    def save(self):
        """Write the cache file (no-op with cache=False)."""
        if not self.cache:
            return
        self.cache_file.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.cache_file.with_suffix(".tmp")
        tmp.write_text(json.dumps(self.to_dict(), indent=1))
        tmp.replace(self.cache_file)

    # -- pieces ------------------------------------------------------------
    @property
    def grid(self):
        """The stationary grid (see :func:`~validation.models.feedforward.stationary_grid`)."""
        if self._grid is None:
            self._grid = stationary_grid(self.runner, self.speeds, self.duties, params=self.params)
            self._ff = FeedforwardMap.from_grid(self._grid)
            self.save()
        return self._grid

    @property
    def feedforward(self) -> FeedforwardMap:
        """u_ff(p_ref [kPa], N [rpm]) from the stationary grid."""
        if self._ff is None:
            _ = self.grid
        return self._ff

    def has_fit(self, speed) -> bool:
        """The eq. 7 model at ``speed`` is identified (cached)."""
        return float(speed) in self._fits

    def fit(self, speed: float) -> StepFit:
        """The eq. 7 model at ``speed`` from an open-loop step across :data:`IDENT_BAND`
        (identified on first use, then cached)."""
        speed = float(speed)
        check_speed(speed, self.envelope)
        if speed not in self._fits:
            if self.feedforward.authority(speed) < MIN_AUTHORITY:
                lo, hi = self.feedforward.boost_range(speed)
                raise NoAuthority(
                    f"no boost control authority at {speed:g} rpm: steady p_ac is "
                    f"{lo:.1f}-{hi:.1f} kPa over u_wg 0-100 %"
                )
            u0, u1 = ident_step_duties(self.feedforward, speed)
            fit, _ = identify_step_model(self.runner, speed, u0, u1, params=self.params)
            self._fits[speed] = fit
            self.save()
        return self._fits[speed]

    def controllable_speeds(self, speeds=None):
        """The speeds where u_wg moves the steady boost by at least :data:`MIN_AUTHORITY` kPa."""
        return [
            s for s in (speeds or self.speeds) if self.feedforward.authority(s) >= MIN_AUTHORITY
        ]

    def fits(self, speeds=None):
        """Eq. 7 fits at the controllable speeds (of ``speeds``, default the grid)."""
        return [self.fit(s) for s in self.controllable_speeds(speeds)]

    def schedule(self, lam=None, speeds=None) -> GainSchedule:
        """IMC gain schedule over the identified speeds. ``lam``: number, callable,
        sequence, or None = the calibrated lambda(N) if there is one, else 2 s."""
        fits = self.fits(speeds)
        if lam is None:
            lam = self.calibrated_lambda() or DEFAULT_LAMBDA
        models = [(f.speed, f.K, f.zeta, f.T) for f in fits]
        return GainSchedule(models, lam)

    def _calibrated(self, key):
        c = self.calibration
        if not c:
            return None
        rows = [r for r in c["per_speed"] if r.get("lambda") is not None]
        s = np.array([r["speed"] for r in rows])
        v = np.array([r.get(key, 0.0) for r in rows])
        return lambda n: float(np.interp(n, s, v))

    def calibrated_lambda(self):
        """Callable speed -> lambda [s] from :func:`~validation.tuning.lambda_schedule.calibrate`, or None."""
        return self._calibrated("lambda")

    def calibrated_ff_tau(self):
        """Callable speed -> feedforward low-pass tau [s] from the calibration, or None."""
        return self._calibrated("ff_tau")

    def controller(
        self,
        lam=None,
        ff_error=0.0,
        Ts=0.01,
        anti_windup=True,
        speed=None,
        ff_error_band=None,
        ff_tau=None,
    ) -> BoostPID:
        """A :class:`BoostPID` with this design's feedforward and IMC gains.

        ``lam``/``ff_tau``: None = calibrated values if a calibration exists, else
        lambda = 2 s and no feedforward filter (the paper's controller).
        ``speed``: if given, only that speed is identified (a single-speed
        schedule); else the whole grid is.
        """
        sched = self.schedule(lam, speeds=[speed] if speed is not None else None)
        if ff_tau is None:
            ff_tau = (self.calibrated_ff_tau() if lam is None else None) or 0.0
        return BoostPID(
            sched,
            self.feedforward,
            Ts=Ts,
            ff_error=ff_error,
            ff_error_band=ff_error_band,
            anti_windup=anti_windup,
            ff_tau=ff_tau,
        )
