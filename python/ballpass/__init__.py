"""ballpass: dynamic ball passing frequencies of rolling ball bearings with
localized defects (Niu et al., J. Sound Vib. 2015), from Python.

Every function runs the library the ``ballpass`` command runs, with the same
cases, keys and validation, and returns its ``--json`` results as dicts and
its signals as numpy arrays::

    >>> import ballpass
    >>> k = ballpass.kinematics(bearing="skf6205", shaft_rpm=1797)
    >>> round(k["bpfo_hz"], 2)
    107.36
    >>> r = ballpass.simulate(set={"defect.race": "outer", "simulation.duration_s": 0.1})
    >>> ballpass.envelope(r.signals["housing_acceleration_y"], r.fs,
    ...                   bearing="niu2015", shaft_hz=250)["diagnosis"]
    'outer'

A case is a dict shaped like the TOML file (``{"operating": {"shaft_rpm":
3000}}``), a path to one, or a preset name; ``set={"section.key": value}``
overrides keys as ``--set section.key=value`` does. Bad input raises
:class:`CaseError` (a ``ValueError``) with the command line's message, which
names the key and its allowed range. Long calls release the GIL and stop on
Ctrl-C (``KeyboardInterrupt``).
"""

from __future__ import annotations

import csv as _csv
import json as _json
import os as _os
import sys as _sys
import tempfile as _tempfile
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as _np

from . import _native
from ._native import CaseError, SimulationError, __version__

__all__ = [
    "CaseError",
    "SimulationError",
    "Simulation",
    "Ensemble",
    "presets",
    "load_case",
    "kinematics",
    "quasistatic",
    "simulate",
    "ensemble",
    "envelope",
    "study",
    "dataset",
    "__version__",
]

Case = Union[None, str, "_os.PathLike[str]", Mapping[str, Any]]
Progress = Union[bool, None, Callable[[float, float], Any]]


def _progress(p: Progress, what: str) -> Optional[Callable[[float, float], Any]]:
    """None, a callable(done, total), or True for a line on stderr."""
    if p is None or p is False:
        return None
    if callable(p):
        return p

    def show(done: float, total: float) -> None:
        pct = 100.0 * done / total if total else 100.0
        end = "\n" if total and done >= total else ""
        _sys.stderr.write(f"\r{what} {pct:5.1f} %{end}")
        _sys.stderr.flush()

    return show


def presets() -> Dict[str, str]:
    """The built-in bearing presets, name → description.

    >>> "skf6205" in ballpass.presets()
    True
    """
    return _native.presets()


def load_case(case: Case = None, set: Optional[Mapping[str, Any]] = None, *, bearing: Optional[str] = None) -> Dict[str, Any]:
    """The resolved case as a dict: the preset's values with the case's keys
    and ``set`` over them, validated.

    >>> ballpass.load_case("skf6205", set={"operating.shaft_rpm": 1797})["operating"]["shaft_rpm"]
    1797.0
    """
    return _native.load_case(case, set, bearing)


def kinematics(
    bearing: Optional[str] = None,
    shaft_rpm: Optional[float] = None,
    loaded: bool = False,
    set: Optional[Mapping[str, Any]] = None,
    *,
    case: Case = None,
    contact_angle_deg: Optional[float] = None,
    gyroscopic: bool = True,
) -> Dict[str, Any]:
    """Fault frequencies from geometry (``ballpass kinematics --json``):
    ``shaft_hz``, ``bpfo_hz``, ``bpfi_hz``, ``ftf_hz``, ``bsf_hz``,
    ``contact_angle_deg``. With ``loaded=True``, at the loaded contact angles
    and orbit speed of the quasi-static equilibrium under the case's loads
    (``set`` applies), as ``--loaded`` does.

    >>> ballpass.kinematics(bearing="skf6205", shaft_rpm=1797)["bpfo_hz"]  # doctest: +ELLIPSIS
    107.36...
    """
    return _native.kinematics(bearing, None if shaft_rpm is None else float(shaft_rpm), loaded, set, case, contact_angle_deg, gyroscopic)


def quasistatic(case: Case = None, set: Optional[Mapping[str, Any]] = None, *, bearing: Optional[str] = None, gyroscopic: bool = True, force: bool = False) -> Dict[str, Any]:
    """The Jones–Harris equilibrium under the case's loads and speed
    (``ballpass quasistatic --json``): ball loads, contact angles,
    deflections, cage speed, warnings.

    >>> q = ballpass.quasistatic(set={"operating.radial_load_n": 1500})
    >>> len(q["balls"]) > 0
    True
    """
    return _native.quasistatic(case, set, bearing, gyroscopic, force)


class Simulation:
    """One simulated case.

    - ``summary``: the ``simulate --json`` dict (``bpfo_hz_dynamic``,
      ``skidding_percent``, ``bpfo_hz_envelope``, ``backend``, ...);
    - ``signals``: name → 1-D array at ``fs`` over the recorded window, named
      as ``simulate --out`` names its files (``housing_acceleration_y``,
      ``cage_speed_rad_s``, ``ball1_orbit_speed_rad_s``, ...; float64 on the
      f64 reference; the kernels record the housing signals, float32);
    - ``fs``: their rate (Hz); ``t``: their time axis (s, from the start of settling);
    - ``series``: records with their own time axes: ``impacts`` (columns),
      ``crossing`` (one ball crossing a defect, every step), ``resampled``
      (the housing signal at ``simulation.sample_rate_hz``);
    - ``backend``, ``adapter``: where it ran; ``case``: the resolved case.
    """

    def __init__(self, d: Dict[str, Any]):
        self.summary: Dict[str, Any] = d["summary"]
        self.signals: Dict[str, _np.ndarray] = d["signals"]
        self.fs: float = d["fs"]
        self.t: _np.ndarray = d["t"]
        self.series: Dict[str, Any] = d["series"]
        self.backend: str = d["backend"]
        self.adapter: Optional[str] = d["adapter"]
        self.note: str = d["note"]
        self.case: Dict[str, Any] = d["case"]
        self.quasistatic: Optional[Dict[str, Any]] = d.get("quasistatic")

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"<ballpass.Simulation {s.get('preset')} at {s.get('shaft_rpm')} r/min on {self.backend}: "
            f"BPFO {s.get('bpfo_hz_dynamic'):.3f} Hz dynamic, {len(self.t)} samples at {self.fs:g} Hz>"
        )


def simulate(
    case: Case = None,
    set: Optional[Mapping[str, Any]] = None,
    backend: Optional[str] = None,
    progress: Progress = False,
    *,
    bearing: Optional[str] = None,
) -> Simulation:
    """Simulates one case (``ballpass simulate``). ``backend``: ``cpu`` (the
    f64 reference, every series), ``gpu``, ``auto`` or ``cpu-f32`` (the
    kernels); None takes the case's ``simulation.backend``, else ``cpu``, as
    the command line does. ``progress``: True for a line on stderr, or a
    callable ``(steps_done, steps)``.

    >>> r = ballpass.simulate(set={"operating.shaft_rpm": 3000, "simulation.duration_s": 0.05})
    >>> r.signals["housing_acceleration_y"].dtype
    dtype('float64')
    """
    return Simulation(_native.simulate(case, set, bearing, backend, _progress(progress, "simulating")))


class Ensemble:
    """Many variants of a case.

    - ``results``: one dict per variant (the ``ensemble --json`` objects:
      the ``simulate --json`` keys, ``index``, ``backend``, ``adapter``, the
      varied ``parameters``, ``diverged`` when it did);
    - ``signals`` / ``signals_z``: the housing acceleration along y / z,
      float32, a row per variant (NaN past a diverged variant's end), at
      ``fs`` on the time axis ``t``;
    - ``impacts``: per variant, the impact columns;
    - ``backend``, ``adapter``, ``note``, ``varied``, ``wall_seconds``.
    """

    def __init__(self, d: Dict[str, Any]):
        self.results: List[Dict[str, Any]] = d["results"]
        self.signals: _np.ndarray = d["signals_y"]
        self.signals_z: _np.ndarray = d["signals_z"]
        self.fs: float = d["fs"]
        self.t: _np.ndarray = d["t"]
        self.impacts: List[Dict[str, Any]] = d["impacts"]
        self.backend: str = d["backend"]
        self.adapter: str = d["adapter"]
        self.note: str = d["note"]
        self.varied: List[str] = d["varied"]
        self.wall_seconds: float = d["wall_seconds"]

    def __len__(self) -> int:
        return len(self.results)

    def to_pandas(self):
        """The results as a DataFrame: a row per variant, the scalar keys as
        columns and each varied parameter as a column of its own (its key)."""
        import pandas as pd

        rows = []
        for r in self.results:
            row = {k: v for k, v in r.items() if not isinstance(v, (dict, list))}
            row.update(r.get("parameters", {}))
            rows.append(row)
        return pd.DataFrame(rows)

    def __repr__(self) -> str:
        return f"<ballpass.Ensemble of {len(self.results)} variants on {self.backend}, varied {self.varied}>"


def ensemble(
    case: Case = None,
    variants: int = 8,
    vary: Optional[Mapping[str, Any]] = None,
    backend: Optional[str] = None,
    *,
    random: bool = False,
    seed: int = 1,
    chunk: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
    bearing: Optional[str] = None,
    progress: Progress = False,
) -> Ensemble:
    """Runs variants of a case in lockstep (``ballpass ensemble``). ``vary``
    maps keys to a range ``(lo, hi)`` (spread evenly over the variants, or
    drawn uniformly with ``random=True`` from ``seed`` and each variant's
    index) or a list of values (cycled). ``backend`` None takes the case's
    ``simulation.backend``, else ``auto`` (a hardware GPU, else the CPU f64
    reference), as the command line does.

    >>> e = ballpass.ensemble(variants=4, vary={"traction.mu_inf": (0.02, 0.08)},
    ...                       set={"simulation.duration_s": 0.05}, backend="cpu")
    >>> e.signals.shape[0]
    4
    """
    return Ensemble(_native.ensemble(case, variants, vary, random, seed, backend, chunk, set, bearing, _progress(progress, "variants")))


def envelope(
    x: Any,
    fs: Optional[float] = None,
    bearing: Union[None, str, Mapping[str, Any]] = None,
    shaft_hz: Union[None, float, Sequence[float]] = None,
    band: Union[None, str, Sequence[float]] = None,
    *,
    run: Optional[Simulation] = None,
    whiten: bool = False,
    window: float = 0.15,
    harmonics: int = 5,
) -> Union[Dict[str, Any], List[Dict[str, Any]]]:
    """Envelope analysis (``ballpass envelope --json``) of a 1-D signal, or of
    each row of a 2-D array (one dict per row). ``bearing`` (a preset or a
    case/bearing TOML) and ``shaft_hz`` (one, or one per row) give the fault
    frequencies for a diagnosis; ``band`` is ``"auto"`` (default), ``"LO:HI"``
    or ``(lo, hi)`` in Hz. ``run``, a :class:`Simulation`, supplies ``fs``,
    the bearing and speed, and centres the search on its dynamic BPFs (as
    ``--case RUN_DIR``). Each dict has the report's keys (``diagnosis``,
    ``band_hz``, ``located``, ``fault_scores``, ``peaks``, ...) and the
    squared envelope spectrum as ``ses_frequency_hz`` and ``ses_amplitude``.

    >>> t = np.arange(50000) / 50000.0
    >>> x = np.random.default_rng(1).normal(size=t.size)
    >>> ballpass.envelope(x, 50000.0)["diagnosis"]
    'none'
    """
    a = _np.asarray(x, dtype=_np.float64)
    if a.ndim not in (1, 2):
        raise ValueError(f"x has {a.ndim} dimensions: give a 1-D signal or a 2-D array of one signal per row")
    if fs is None:
        if run is None:
            raise ValueError("fs is required: the sampling rate in Hz (or give run=)")
        fs = run.fs
    if band is not None and not isinstance(band, str):
        lo, hi = band
        band = f"{float(lo)!r}:{float(hi)!r}"
    if shaft_hz is not None and not _np.isscalar(shaft_hz):
        shaft_hz = [float(v) for v in _np.asarray(shaft_hz, dtype=_np.float64).ravel()]
    run_case = run.case if run is not None else None
    run_summary = _json.dumps(run.summary) if run is not None else None
    out = _native.envelope(
        _np.ascontiguousarray(_np.atleast_2d(a)), float(fs), bearing, shaft_hz, band, whiten, float(window), int(harmonics), run_case, run_summary
    )
    return out[0] if a.ndim == 1 else out


def _read_table(out: str, stem: str):
    """The table `stem` of a run folder: a DataFrame (pandas), else a dict of
    numpy arrays read from the CSV (numbers as float64, text as str)."""
    parquet = _os.path.join(out, stem + ".parquet")
    path = _os.path.join(out, stem + ".csv")
    try:
        import pandas as pd
    except ImportError:
        pd = None
    if pd is not None:
        try:
            return pd.read_parquet(parquet)
        except ImportError:
            return pd.read_csv(path)
    with open(path, newline="") as f:
        rows = list(_csv.reader(f))
    header, body = rows[0], rows[1:]
    cols = Table()
    for j, name in enumerate(header):
        vals = [r[j] if j < len(r) else "" for r in body]
        try:
            cols[name] = _np.array([float(v) if v != "" else _np.nan for v in vals], dtype=_np.float64)
        except ValueError:
            cols[name] = _np.array(vals, dtype=str)
    return cols


class Table(dict):
    """Without pandas: column name → numpy array, with ``attrs`` as a
    DataFrame has them."""

    def __init__(self, *args: Any, **kw: Any):
        super().__init__(*args, **kw)
        self.attrs: Dict[str, Any] = {}


def _attach(table, meta: Dict[str, Any]):
    table.attrs.update(meta)
    return table


def _spec_out(spec: Any, out: Optional[Union[str, "_os.PathLike[str]"]], what: str) -> Optional[str]:
    if out is not None:
        return _os.fspath(out)
    if isinstance(spec, Mapping):
        return _tempfile.mkdtemp(prefix=f"ballpass-{what}-")
    return None


def study(
    spec: Union[str, "_os.PathLike[str]", Mapping[str, Any]],
    out: Optional[Union[str, "_os.PathLike[str]"]] = None,
    backend: Optional[str] = None,
    *,
    shard: Union[None, str, Sequence[int]] = None,
    chunk: Optional[int] = None,
    progress: Progress = False,
):
    """Runs a study (``ballpass study``): a TOML path, or a dict shaped like
    the file (a relative ``[study] base`` is taken from the working
    directory). Returns the results table (``results.parquet``), a row per
    variant, as a DataFrame — a dict of arrays without pandas — with
    ``attrs["summary"]`` (``summary.json``) and ``attrs["out"]``, the folder
    written: ``out``, else the command line's default next to the file, or
    a new temporary folder for a dict. A rerun into the same folder resumes.

    >>> df = ballpass.study("examples/studies/speed.toml", out="runs/speed", backend="cpu")
    """
    d = _native.study(spec, _spec_out(spec, out, "study"), backend, shard, chunk, _progress(progress, "chunks"))
    meta = {k: v for k, v in d.items() if k != "summary"}
    meta["summary"] = d["summary"]
    return _attach(_read_table(d["out"], "results"), meta)


def dataset(
    spec: Union[str, "_os.PathLike[str]", Mapping[str, Any]],
    out: Optional[Union[str, "_os.PathLike[str]"]] = None,
    backend: Optional[str] = None,
    *,
    shard: Union[None, str, Sequence[int]] = None,
    progress: Progress = False,
):
    """Generates a labelled data set (``ballpass dataset``) from a TOML path
    or a dict shaped like the file. Returns the labels table
    (``labels.parquet``: a row per segment, row ``i`` labelling row ``i`` of
    ``signals.npy``) as a DataFrame — a dict of arrays without pandas — with
    ``attrs["report"]``, ``attrs["out"]`` and ``attrs["signals"]`` (the path
    of ``signals.npy``: ``np.load(path, mmap_mode="r")``).

    >>> labels = ballpass.dataset("examples/datasets/niu2015-quick.toml", out="data/quick")
    """
    d = _native.dataset(spec, _spec_out(spec, out, "dataset"), backend, shard, _progress(progress, "simulations"))
    meta = dict(d)
    meta["signals"] = _os.path.join(d["out"], "signals.npy")
    return _attach(_read_table(d["out"], "labels"), meta)
