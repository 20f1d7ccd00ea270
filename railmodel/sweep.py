"""Resumable speed x braking x coupler sweeps of dynamic runs, on a local pool or a Dask cluster.

A sweep is the Cartesian grid ``case x coupler x speed x braking`` of
dynamic runs (:func:`run_one`, which calls :func:`railmodel.simulation.simulate`);
a *case* is one scenario file (its stem names it: ``curve_braking``,
``turnout_braking``, ...). The engine is :mod:`dask.distributed`: a
:class:`distributed.LocalCluster` of worker processes by default, or the
cluster whose scheduler address is given.

Layout of a sweep directory ``DIR``::

    DIR/sweep.json          cases (scenario files) and the simulated duration of the sweep
    DIR/runs/<key>.json     one record per finished run (written atomically when it finishes)
    DIR/runs/<key>.nc       its time series (NetCDF, written atomically by the worker)
    DIR/summary.csv         one row per run (rebuilt from DIR/runs at the end of every sweep)
    DIR/sweep.nc            the grid as an xarray Dataset over case x coupler x speed_kmh x braking

Resuming: a run whose record exists is never computed again, so a rerun of
the same command computes only the missing runs and a killed sweep loses
only the runs that were in flight. A run that derails or stops converging is
a result (status ``derailed`` / ``diverged``); an exception in a run is
recorded as status ``failed`` with its message, and the sweep goes on
(``retry_failed`` computes those again).

The NetCDF files are written by the workers into ``DIR/runs``: on a cluster,
``DIR`` must be on a file system the workers see under the same path.

For a pushing scenario (a train whose effort is traction), the sweep's
``braking`` axis sets the traction coefficient.
"""

import functools
import json
import math
import os
import traceback
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from railmodel.config.schema import COUPLER_NAMES, KMH
from railmodel.errors import RailmodelError
from railmodel.files import atomic_path, write_text

#: run statuses: a finished run; derailment; solver failure; an exception in the run
#: the coupler names of the command line and their scenario keys
#: scalar figures of a run summary that go into summary.csv and the cube
FIGURES = ("max_Y_Q", "max_Y_Q_raw", "quasi_static_Y_Q", "dmc", "max_Y_N", "max_H_N", "max_H_Q", "max_bogie_H_N",
           "max_bogie_H_Q", "dmc_H", "dmc_bogie", "curving_Y_Q", "dmc_curving", "max_Y_Q_2m", "max_H_N_2m", "prudhomme_limit_N",
           "track_shift_ratio", "max_unloading", "max_chatter_s", "total_chatter_s", "margin_to_nadal", "nadal_limit",
           "wall_s", "sim_time_s")
#: the DMC of each evaluation basis (railmodel.evaluation): per wheel, per wheelset, per bogie over the
#: quasi-static Y/Q of eqs. (4)-(5); per wheel over the steady-curving Y/Q (railmodel.curving)
DMC_BASES = {"wheel": "dmc", "wheelset": "dmc_H", "bogie": "dmc_bogie", "curving": "dmc_curving"}
#: the quasi-static quotient each basis's DMC multiplies
DMC_REFERENCE = {"wheel": "quasi_static_Y_Q", "wheelset": "quasi_static_Y_Q", "bogie": "quasi_static_Y_Q",
                 "curving": "curving_Y_Q"}
#: the evaluation bases in words, for figures and text output
BASIS_TITLES = {"wheel": "per wheel: Y/Q (Nadal's basis)",
                "wheelset": "per wheelset: SigmaY / Q of the flanging wheel",
                "bogie": "per bogie: mean SigmaY / mean Q (eqs. (4)-(5))",
                "curving": "steady curving: per-wheel Y/Q over the steady-curving Y/Q"}
#: per-patch outputs kept in a sweep's run files (the tread / flange share of the load); the others are
#: left out to keep a 10 s run near 13 MB (``railmodel simulate --out`` writes everything)
KEEP_PATCH_OUTPUTS = ("patch_normal_force",)
#: decimals kept of grid values (speed km/h, braking coefficient): absorbs float rounding of ranges
GRID_DECIMALS = 9
#: the largest number of values one grid axis may have
MAX_AXIS_VALUES = 1000


class SweepError(RailmodelError):
    """A bad sweep specification (grid, couplers, directory): names the option and what was expected."""


# --- the grid -------------------------------------------------------------------------------------------


def parse_values(text, option, minimum=None, positive=False):
    """Grid values from ``"a,b,c"`` or an inclusive range ``"start:stop:step"``.

    The range includes ``stop`` when it is ``start`` plus a whole number of
    steps up to float rounding (``0:0.6:0.1`` gives 0, 0.1, ..., 0.6); values
    are rounded to :data:`GRID_DECIMALS` decimals, so ``0.1 * 3`` is 0.3.

    Parameters
    ----------
    text : str
        The option's value.
    option : str
        Option name for error messages (e.g. ``--braking``).
    minimum : float, optional
        Smallest allowed value.
    positive : bool
        Values must be > 0.

    Returns
    -------
    list of float
        Sorted, without duplicates.

    Raises
    ------
    SweepError
        Unparseable numbers, a step that is not positive, a stop before the
        start or not on the grid of steps, duplicates, out-of-range values.
    """
    text = str(text).strip()
    if not text:
        raise SweepError(f"{option}: empty; expected comma-separated values or start:stop:step")

    def number(s):
        try:
            x = float(s)
        except ValueError:
            raise SweepError(f"{option}: {s.strip()!r} is not a number (in {text!r})") from None
        if not math.isfinite(x):
            raise SweepError(f"{option}: {s.strip()!r} is not a finite number")
        return x

    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise SweepError(f"{option}: {text!r}: a range is start:stop:step (three numbers)")
        start, stop, step = (number(p) for p in parts)
        if not step > 0:
            raise SweepError(f"{option}: {text!r}: the step must be positive, got {step:g}")
        if stop < start:
            raise SweepError(f"{option}: {text!r}: stop {stop:g} is below start {start:g}")
        n = (stop - start) / step
        whole = round(n)
        if abs(n - whole) > 1e-6:
            raise SweepError(f"{option}: {text!r}: stop {stop:g} is not start {start:g} plus a whole number "
                             f"of steps {step:g} ({n:.4f} steps); the range includes its stop")
        if whole + 1 > MAX_AXIS_VALUES:
            raise SweepError(f"{option}: {text!r} gives {whole + 1} values, more than {MAX_AXIS_VALUES}")
        values = [round(start + i * step, GRID_DECIMALS) for i in range(whole + 1)]
        values[-1] = round(stop, GRID_DECIMALS)
    else:
        items = text.split(",")
        if any(not p.strip() for p in items):
            raise SweepError(f"{option}: {text!r} has an empty item between commas")
        values = [round(number(p), GRID_DECIMALS) for p in items]
    if len(set(values)) != len(values):
        dup = sorted({v for v in values if values.count(v) > 1})
        raise SweepError(f"{option}: {text!r}: repeated value(s) {', '.join(f'{v:g}' for v in dup)}")
    for v in values:
        if positive and not v > 0:
            raise SweepError(f"{option}: {v:g} must be positive")
        if minimum is not None and v < minimum:
            raise SweepError(f"{option}: {v:g} is below the minimum {minimum:g}")
    return sorted(values)


def parse_couplers(text, option="--coupler"):
    """Coupler kinds from ``"scharfenberg,buffer-chain"`` (scenario spelling ``buffer_chain`` accepted)."""
    names = [p.strip() for p in str(text).split(",")]
    out = []
    for name in names:
        key = COUPLER_NAMES.get(name) or (name if name in COUPLER_NAMES.values() else None)
        if key is None:
            raise SweepError(f"{option}: {name!r} is not a coupler kind; expected {' or '.join(COUPLER_NAMES)}")
        if key in out:
            raise SweepError(f"{option}: {name!r} given twice")
        out.append(key)
    return out


def _fmt(x):
    """A grid value for a run key: fixed 6 decimals without trailing zeros (40 -> '40', 0.1 -> '0.1')."""
    return format(round(float(x), 6), ".6f").rstrip("0").rstrip(".")


def run_key(case, coupler, speed_kmh, braking):
    """File-safe name of one run, e.g. ``turnout_braking__scharfenberg__v40__mu0.4``."""
    return f"{case}__{coupler}__v{_fmt(speed_kmh)}__mu{_fmt(braking)}"


def case_name(scenario_path):
    """The case a scenario file stands for in a sweep: its file stem."""
    return Path(scenario_path).stem


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep. ``braking`` is the braking (or, for a pushing train, traction) coefficient."""

    case: str
    scenario: str  # path of the scenario file (absolute)
    coupler: str  # scharfenberg | buffer_chain
    speed_kmh: float
    braking: float
    duration: float = None  # s; None = the scenario's

    @property
    def key(self):
        return run_key(self.case, self.coupler, self.speed_kmh, self.braking)


def sweep_grid(scenarios, speeds_kmh, braking, couplers, duration=None):
    """All runs of a sweep, case by case, coupler, speed and braking (the order they are submitted)."""
    specs = []
    for path in scenarios:
        path = str(Path(path).resolve())
        for coupler in couplers:
            for v in speeds_kmh:
                for mu in braking:
                    specs.append(RunSpec(case_name(path), path, coupler, float(v), float(mu), duration))
    return specs


# --- one run ----------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def train_efforts(scenario_path):
    """The effort kinds (``braking``, ``traction``, ``none``) of a scenario's train; loaded once per process."""
    from railmodel.config import load_scenario

    return frozenset(load_scenario(scenario_path).train.efforts)


def effort_overrides(efforts, coefficient):
    """Scenario overrides that set the train's effort coefficient: braking, or traction for a pushing train.

    ``efforts``: the effort kinds of the train's vehicles (:func:`train_efforts`).
    """
    kinds = {e for e in efforts if e != "none"}
    if kinds == {"traction"}:
        return {"traction_coefficient": coefficient}
    return {"braking_coefficient": coefficient}


def load_run_scenario(scenario_path, speed_kmh, braking, coupler):
    """The scenario of one run with its speed, effort coefficient and coupler kind replaced."""
    from railmodel.config import load_scenario

    return load_scenario(scenario_path, speed=speed_kmh / KMH, coupler=coupler,
                         **effort_overrides(train_efforts(str(scenario_path)), braking))


def run_one(scenario_path, speed_kmh, braking, coupler, duration, out_dir):
    """One dynamic run of a sweep: simulate, write its NetCDF atomically, return its summary.

    Parameters
    ----------
    scenario_path : str
        Scenario YAML file.
    speed_kmh : float
        Initial speed, km/h.
    braking : float
        Braking coefficient of the braking vehicles (traction coefficient for
        a pushing train).
    coupler : str
        ``scharfenberg`` or ``buffer_chain``, every coupler of the train.
    duration : float or None
        Simulated time, s (None: the scenario's).
    out_dir : str
        Directory of the run files; the time series go to ``<key>.nc``.

    Returns
    -------
    dict
        :func:`railmodel.simulation.summarise`'s summary (JSON-able) and
        ``netcdf``, the file name of the time series.

    Notes
    -----
    The time series are stored compact: every output of the run's Dataset in
    float32 (7 significant digits: 0.01 N of a 100 kN force) but the
    per-patch contact details other than :data:`KEEP_PATCH_OUTPUTS`.
    """
    from railmodel.simulation import simulate

    setup = load_run_scenario(scenario_path, speed_kmh, braking, coupler)
    result = simulate(setup, duration=duration)
    ds = result.dataset
    ds = ds.drop_vars([v for v in ds.data_vars if v.startswith("patch_") and v not in KEEP_PATCH_OUTPUTS])
    encoding = {v: {"dtype": "float32"} for v in ds.data_vars if ds[v].dtype.kind == "f"}
    name = run_key(case_name(scenario_path), coupler, speed_kmh, braking) + ".nc"
    path = Path(out_dir) / name
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="scipy", encoding=encoding)
    return dict(result.summary, netcdf=name)


def warm_up(specs):
    """Build each case's contact table and compile the numba kernels once, in this process.

    Workers then load both from the disk caches instead of building the same
    table (about 2 min for the turnout) and compiling the same kernels side by
    side, which also races on numba's cache index. A run of two time steps of
    every case does both.
    """
    from railmodel.simulation import simulate

    first = {}
    for s in specs:
        first.setdefault(s.scenario, s)
    for spec in first.values():
        setup = load_run_scenario(spec.scenario, spec.speed_kmh, spec.braking, spec.coupler)
        simulate(setup, duration=2 * setup.scenario.simulation.time_step, curving=False)


run_one.warm_up = warm_up


def run_status(summary):
    """``ok``, ``derailed`` or ``diverged`` (solver failure) from a run summary."""
    if not summary.get("derailed"):
        return "ok"
    cause = (summary.get("derailment") or {}).get("cause", "")
    return "diverged" if cause == "solver failure" else "derailed"


def execute(spec, runs_dir, run_fn=None):
    """Run one spec on a worker: the run's record (spec, status, summary or error). Never raises on a run error."""
    import time

    run_fn = run_fn or run_one
    t0 = time.perf_counter()
    try:
        summary = run_fn(spec.scenario, spec.speed_kmh, spec.braking, spec.coupler, spec.duration, str(runs_dir))
        status, error = run_status(summary), None
    except Exception as err:  # a failing run is a result of the sweep, not its end
        summary, status = None, "failed"
        error = f"{type(err).__name__}: {err}\n" + "".join(traceback.format_exception(err)[-6:])
    return {"key": spec.key, "spec": asdict(spec), "status": status, "error": error, "summary": summary,
            "worker_wall_s": time.perf_counter() - t0,
            "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")}


# --- the sweep directory ------------------------------------------------------------------------------------


class SweepWarning(UserWarning):
    """A resumed sweep whose inputs changed since its first runs."""


def _sha256(path):
    import hashlib

    p = Path(path)
    return hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None


def _check_manifest(out, specs, duration):
    """Create or check DIR/sweep.json: one duration per directory, one scenario file per case.

    A scenario file whose content changed since the directory's first sweep
    is warned about (:class:`SweepWarning`): the runs already there were made
    with the old content. Only the scenario file itself is hashed, not the
    train, vehicle and track files it names.
    """
    import warnings

    path = out / "sweep.json"
    cases = {s.case: s.scenario for s in specs}
    hashes = {case: _sha256(scenario) for case, scenario in cases.items()}
    if path.exists():
        old = json.loads(path.read_text())
        if old.get("duration") != duration:
            raise SweepError(f"{path}: the runs there were simulated with --duration {old.get('duration')} "
                             f"(None = the scenario's), this sweep asks {duration}: use another --out")
        for case, scenario in cases.items():
            known = old["cases"].get(case)
            if known is not None and known != scenario:
                raise SweepError(f"{path}: case {case!r} is {known} there, not {scenario}: use another --out")
            before = old.get("scenario_sha256", {}).get(case)
            if before is not None and before != hashes[case]:
                warnings.warn(f"{scenario} changed since the first runs in {out}: those runs keep the old "
                              f"content (use another --out for a clean sweep)", SweepWarning, stacklevel=3)
        cases = dict(old["cases"], **cases)
        hashes = dict(old.get("scenario_sha256", {}), **{c: h for c, h in hashes.items()
                                                        if c not in old.get("scenario_sha256", {})})
    write_text(path, json.dumps({"duration": duration, "cases": cases, "scenario_sha256": hashes}, indent=2) + "\n")


def validate_grid(specs):
    """Load every case's scenario at the grid's extremes so that a bad value fails before any run."""
    seen = set()
    for s in specs:
        seen.add((s.scenario, s.coupler))
    for scenario, coupler in sorted(seen):
        own = [s for s in specs if s.scenario == scenario and s.coupler == coupler]
        for v in {min(s.speed_kmh for s in own), max(s.speed_kmh for s in own)}:
            load_run_scenario(scenario, v, max(s.braking for s in own), coupler)


def load_records(out_dir):
    """Every run record of a sweep directory (``DIR/runs/*.json``), sorted by key."""
    runs = Path(out_dir) / "runs"
    if not runs.is_dir():
        raise SweepError(f"{out_dir}: not a sweep directory (no runs/ in it)")
    return [json.loads(p.read_text()) for p in sorted(runs.glob("*.json"))]


#: columns of summary.csv
COLUMNS = ("case", "coupler", "speed_kmh", "braking", "status") + FIGURES + (
    "derailed", "derailment_cause", "derailment_time_s", "governing_vehicle", "governing_bogie", "governing_axle",
    "governing_side", "duration_s", "netcdf", "error", "scenario", "key")


def _row(rec):
    s = rec.get("summary") or {}
    spec = rec["spec"]
    g = s.get("governing_wheel") or {}
    d = s.get("derailment") or {}
    row = {"case": spec["case"], "coupler": spec["coupler"], "speed_kmh": spec["speed_kmh"],
           "braking": spec["braking"], "status": rec["status"]}
    row.update({k: s.get(k) for k in FIGURES})
    row.update({
        "derailed": rec["status"] in ("derailed", "diverged"),
        "derailment_cause": d.get("cause"), "derailment_time_s": d.get("time_s"),
        "governing_vehicle": g.get("vehicle"), "governing_bogie": g.get("bogie"),
        "governing_axle": g.get("axle"), "governing_side": g.get("side"),
        "duration_s": spec.get("duration"), "netcdf": s.get("netcdf"),
        "error": (rec.get("error") or "").splitlines()[0] if rec.get("error") else None,
        "scenario": spec["scenario"], "key": rec["key"],
    })
    return row


def summary_table(records):
    """One row per run (:class:`pandas.DataFrame`), sorted by case, coupler, speed and braking."""
    import pandas as pd

    table = pd.DataFrame([_row(r) for r in records], columns=COLUMNS)
    return table.sort_values(["case", "coupler", "speed_kmh", "braking"], ignore_index=True)


def sweep_cube(records):
    """The runs as an :class:`xarray.Dataset` over ``case x coupler x speed_kmh x braking``.

    See :func:`cube_of_table`; ``records`` are the run records of a sweep.
    """
    return cube_of_table(summary_table(records))


def cube_of_table(table):
    """A summary table (:func:`summary_table`, or a summary.csv read back) as a cube over the grid.

    The coordinates are the union of the runs' values; a grid point without
    a run is NaN (status ``""``). Variables: :data:`FIGURES` (NaN where the
    table lacks a column: a summary.csv of an older release), ``derailed``
    (1 derailed or diverged, 0 not, NaN missing or failed) and ``status``.
    """
    import xarray as xr

    index = ["case", "coupler", "speed_kmh", "braking"]
    coords = {k: np.array(sorted(table[k].unique())) for k in index}
    shape = tuple(len(coords[k]) for k in index)
    data = {k: np.full(shape, np.nan) for k in FIGURES + ("derailed",)}
    status = np.full(shape, "", dtype=object)
    pos = [{v: i for i, v in enumerate(coords[k])} for k in index]
    for row in table.itertuples(index=False):
        r = row._asdict()
        at = tuple(p[r[k]] for p, k in zip(pos, index))
        status[at] = r["status"]
        for k in FIGURES:
            value = r.get(k)
            data[k][at] = np.nan if value is None else value
        if r["status"] != "failed":
            data["derailed"][at] = float(r["derailed"])
    units = {k: "N" for k in FIGURES if k.endswith("_N")} | {k: "s" for k in FIGURES if k.endswith("_s")}
    variables = {k: (index, v, {"units": units.get(k, "1")}) for k, v in data.items()}
    variables["status"] = (index, status.astype(str), {"values": "ok | derailed | diverged | failed | '' (no run)"})
    ds = xr.Dataset(variables, coords={k: (k, v) for k, v in coords.items()},
                    attrs={"title": "railmodel sweep", "max_Y_Q": "after the 50 ms rule"})
    ds["speed_kmh"].attrs["units"] = "km/h"
    ds["braking"].attrs["long_name"] = "braking (traction for pushing) coefficient"
    return ds


def write_summary(out_dir):
    """Rebuild ``DIR/summary.csv`` and ``DIR/sweep.nc`` from the run records (atomically); returns the table."""
    out = Path(out_dir)
    records = load_records(out)
    table = summary_table(records)
    write_text(out / "summary.csv", table.to_csv(index=False))
    if records:
        with atomic_path(out / "sweep.nc") as tmp:
            sweep_cube(records).to_netcdf(tmp, engine="scipy")
    return table


# --- executing a sweep -------------------------------------------------------------------------------------


def _local_cluster(workers):
    import logging

    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                        silence_logs=logging.ERROR)


def run_sweep(specs, out_dir, workers=None, scheduler=None, run_fn=None, retry_failed=False, progress=True):
    """Compute the missing runs of a sweep and rebuild its summary and cube.

    Parameters
    ----------
    specs : list of RunSpec
        The grid (:func:`sweep_grid`).
    out_dir : path
        Sweep directory (created). One sweep at a time per directory.
    workers : int, optional
        Local worker processes (default: the machine's CPU count); 0 runs
        every run in this process, one after the other (debugging).
        Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``): the runs go
        to its workers.
    run_fn : callable, optional
        Replaces :func:`run_one` (same signature), e.g. a stand-in in tests.
    retry_failed : bool
        Compute the runs recorded as ``failed`` again.
    progress : bool
        tqdm progress bar.

    Returns
    -------
    dict
        ``computed`` (keys of the runs computed now), ``skipped`` (keys
        already in DIR), ``table`` (summary table, :func:`summary_table`).
    """
    out = Path(out_dir)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    for tmp in runs.glob(".*.tmp"):  # partial files of runs that were in flight when a sweep was killed
        tmp.unlink(missing_ok=True)
    if len({s.duration for s in specs}) > 1:
        raise SweepError("one sweep directory holds one simulated duration")
    _check_manifest(out, specs, specs[0].duration if specs else None)
    done = set()
    for p in runs.glob("*.json"):
        if retry_failed and json.loads(p.read_text())["status"] == "failed":
            continue
        done.add(p.stem)
    todo = [s for s in specs if s.key not in done]
    skipped = [s.key for s in specs if s.key in done]
    computed = []

    def save(record):
        write_text(runs / f"{record['key']}.json", json.dumps(record, indent=1) + "\n")
        computed.append(record["key"])

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(specs), initial=len(skipped), unit="run", desc="sweep", dynamic_ncols=True)
    try:
        if todo and scheduler is None and workers == 0:
            for spec in todo:
                save(execute(spec, runs, run_fn))
                if bar is not None:
                    bar.update()
        elif todo:
            warm = getattr(run_fn or run_one, "warm_up", None)  # the real runner has one, stand-ins not
            if warm is not None:
                warm(todo)
            _run_distributed(todo, runs, run_fn, save, bar, workers, scheduler)
    finally:
        if bar is not None:
            bar.close()
        table = write_summary(out)
    return {"computed": computed, "skipped": skipped, "table": table}


def _run_distributed(todo, runs, run_fn, save, bar, workers, scheduler):
    """Submit the runs to a Dask cluster (the given scheduler, or a local one) and save each as it finishes."""
    from distributed import Client, as_completed

    cluster = None
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout="20s")
            except OSError as err:
                raise SweepError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler ({err})") from None
        else:
            cluster = _local_cluster(workers or os.cpu_count() or 1)
            client = Client(cluster)
        with client:
            futures = {client.submit(execute, spec, str(runs), run_fn, key=f"railmodel-{spec.key}", pure=False): spec
                       for spec in todo}
            for future in as_completed(futures):
                spec = futures[future]
                if future.status == "error":  # the worker died running it (e.g. KilledWorker): a failed run
                    err = future.exception()
                    record = {"key": spec.key, "spec": asdict(spec), "status": "failed", "summary": None,
                              "error": f"{type(err).__name__}: {err}",
                              "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")}
                else:
                    record = future.result()
                save(record)
                if bar is not None:
                    bar.update()
    finally:
        if cluster is not None:
            cluster.close()


# --- DMC from a stored sweep ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class DMCEstimate:
    """The dynamic multiplication coefficient read from a sweep for one speed and braking coefficient.

    ``method`` is ``interpolated`` (bilinear between the grid runs around the
    point, all finished without derailing) or ``envelope`` (the largest DMC
    of the case's runs: the point is outside the grid, or a run around it is
    missing, failed, derailed or diverged; ``reason`` says which).
    ``runs`` are the keys of the runs the value comes from (interpolation
    corners, or the envelope's run).
    """

    value: float
    method: str
    reason: str
    case: str
    coupler: str
    runs: tuple


def _bracket(grid, x):
    """Indices of the grid values around ``x`` and the weight of the upper one; None outside the grid.

    A value within 0.01 % of a grid value is that grid value (a scenario's
    11.1111 m/s is the sweep's 40 km/h).
    """
    grid = np.asarray(grid, dtype=float)
    tol = 1e-4 * max(1.0, abs(x))
    hit = np.flatnonzero(np.abs(grid - x) <= tol)
    if hit.size:
        return int(hit[0]), int(hit[0]), 0.0
    if x < grid[0] or x > grid[-1]:
        return None
    j = int(np.searchsorted(grid, x))
    return j - 1, j, (x - grid[j - 1]) / (grid[j] - grid[j - 1])


def dmc_from_sweep(cube, case, coupler, speed_kmh, braking, variable="dmc"):
    """DMC of ``case`` and ``coupler`` at a speed (km/h) and braking coefficient from a sweep cube.

    Bilinear interpolation over speed x braking between the (up to four) grid
    runs around the point when they all finished without derailing; otherwise
    the conservative envelope, the largest DMC over all finished runs of the
    case (every speed, braking coefficient and coupler).

    Parameters
    ----------
    cube : xarray.Dataset
        :func:`sweep_cube` of the sweep's records.
    case, coupler : str
        Case (scenario file stem) and coupler kind (``scharfenberg`` | ``buffer_chain``).
    speed_kmh, braking : float
    variable : str, default ``"dmc"``
        The DMC of one evaluation basis (:data:`DMC_BASES`): ``dmc`` per
        wheel, ``dmc_H`` per wheelset, ``dmc_bogie`` per bogie, ``dmc_curving``
        per wheel over the steady-curving estimate.

    Returns
    -------
    DMCEstimate

    Raises
    ------
    SweepError
        The case is not in the sweep, or none of its runs has a DMC.
    """
    cases = [str(c) for c in cube["case"].values]
    if case not in cases:
        raise SweepError(f"the sweep has no case {case!r} (it has {', '.join(cases)}): choose one with --case")
    of_case = cube.sel(case=case)
    usable = of_case[variable].where((of_case["status"] == "ok") & np.isfinite(of_case[variable]))
    if not np.isfinite(usable.values).any():
        raise SweepError(f"the sweep's case {case!r} has no finished run with a {variable}")
    at = np.unravel_index(int(np.nanargmax(usable.values)), usable.shape)
    top = usable[at]
    envelope_key = run_key(case, str(top["coupler"].values), float(top["speed_kmh"]), float(top["braking"]))

    def envelope(reason):
        return DMCEstimate(float(top), "envelope", reason, case, coupler, (envelope_key,))

    couplers = [str(c) for c in cube["coupler"].values]
    if coupler not in couplers:
        return envelope(f"the sweep has no {coupler} runs")
    field = of_case.sel(coupler=coupler)
    speeds, brakings = field["speed_kmh"].values, field["braking"].values
    bs, bb = _bracket(speeds, speed_kmh), _bracket(brakings, braking)
    if bs is None or bb is None:
        return envelope(f"{speed_kmh:g} km/h, braking {braking:g} is outside the sweep's grid "
                        f"({speeds[0]:g}-{speeds[-1]:g} km/h x braking {brakings[0]:g}-{brakings[-1]:g})")
    corners = [(i, j) for i in sorted({bs[0], bs[1]}) for j in sorted({bb[0], bb[1]})]
    bad = [(speeds[i], brakings[j], str(field["status"].values[i, j]) or "missing") for i, j in corners
           if not np.isfinite(usable.sel(coupler=coupler).values[i, j])]
    if bad:
        what = ", ".join(f"{v:g} km/h x {mu:g}: {s}" for v, mu, s in bad)
        return envelope(f"run(s) around the point not usable ({what})")
    cell = field[variable].isel(speed_kmh=sorted({bs[0], bs[1]}), braking=sorted({bb[0], bb[1]}))
    point = {k: x for k, x, b in (("speed_kmh", speed_kmh, bs), ("braking", braking, bb)) if b[0] != b[1]}
    cell = cell.squeeze(drop=True) if point else cell
    value = float(cell.interp(point) if point else cell.squeeze())
    keys = tuple(run_key(case, coupler, speeds[i], brakings[j]) for i, j in corners)
    points = ", ".join(f"{speeds[i]:g} km/h x {brakings[j]:g}" for i, j in corners)
    how = {1: "the grid run at", 2: "linear between the runs at", 4: "bilinear between the runs at"}[len(corners)]
    return DMCEstimate(value, "interpolated", f"{how} {points}", case, coupler, keys)


def load_cube(out_dir):
    """The cube of a sweep directory: from its run records, or from its summary.csv alone.

    A directory that keeps only the summary table (the shipped study,
    docs/study) is a valid sweep for the DMC tables and the maps.
    """
    out = Path(out_dir)
    if not (out / "runs").is_dir() and (out / "summary.csv").is_file():
        import pandas as pd

        try:
            table = pd.read_csv(out / "summary.csv", keep_default_na=False, na_values=[""])
        except (ValueError, pd.errors.ParserError) as err:
            raise SweepError(f"{out / 'summary.csv'}: not a sweep summary table ({err})") from None
        missing = [c for c in ("case", "coupler", "speed_kmh", "braking", "status") if c not in table.columns]
        if missing:
            raise SweepError(f"{out / 'summary.csv'}: not a sweep summary table (no column {', '.join(missing)})")
        if table.empty:
            raise SweepError(f"{out / 'summary.csv'}: the sweep has no finished runs")
        table = table.astype(object).where(table.notna(), None)
        return cube_of_table(table)
    records = load_records(out_dir)
    if not records:
        raise SweepError(f"{out_dir}: the sweep has no finished runs")
    return sweep_cube(records)


#: the study's sweep shipped with the repository (summary table and figures): the default DMC tables
SHIPPED_STUDY = Path(__file__).resolve().parents[1] / "docs" / "study"


def quick_assessment(setup, sweep_dir=None, case=None, curving=False):
    """The quick assessment (docs/method.md section 7) of a loaded scenario, without simulating.

    Quasi-static Y/Q of the governing wheel (:func:`railmodel.scenario.assess_scenario`)
    times the DMC of a sweep for ``case`` (default: the scenario file's
    stem) and the scenario's coupler, speed and braking (or traction)
    coefficient (:func:`dmc_from_sweep`), on each evaluation basis
    (:data:`DMC_BASES`), against Nadal's limit. Nadal's criterion judges the
    per-wheel quotient, so the verdict (``estimated_dynamic_Y_Q``,
    ``margin_to_nadal``) is that of the ``wheel`` basis; the net-force bases
    give the quotients the study's method, eqs. (4)-(5), stands for.

    Parameters
    ----------
    setup : railmodel.config.ScenarioSetup
    sweep_dir : path, optional
        A sweep directory (its runs, or only its summary.csv). Default: the
        shipped study, :data:`SHIPPED_STUDY` (docs/study of the repository).
    case : str, optional
    curving : bool
        Also solve the scenario's steady curving with the full contact
        (:func:`railmodel.curving.curving_estimate`, about 5 s warm, 20 s with the
        kernels' compilation) and give the
        ``curving`` basis: its Y/Q times ``dmc_curving``.

    Returns
    -------
    dict
        JSON-able: ``quasi_static_Y_Q``, ``quasi_static_wheel``, ``sweep``
        (the table used), ``case``, ``dmc``, ``dmc_method`` (``interpolated``
        | ``envelope``), ``dmc_note``, ``dmc_runs``, ``estimated_dynamic_Y_Q``,
        ``nadal_limit``, ``margin_to_nadal`` (per-wheel basis), ``bases``:
        per basis ``dmc``, ``dmc_method``, ``dmc_note``, ``dmc_runs`` and
        ``estimated_dynamic_quotient`` (None where the sweep has no DMC of
        that basis), ``judged_by_nadal``: the basis Nadal's criterion judges;
        with ``curving``, also ``curving_Y_Q``, ``curving_wheel`` and
        ``curving_note``.
    """
    from railmodel.scenario import assess_scenario

    sc = setup.scenario
    result = assess_scenario(setup)
    g = result.governing
    coefficient = max(sc.braking_coefficient, sc.traction_coefficient)
    coupler = setup.train.couplers[0].kind if setup.train.couplers else sc.coupler
    if sweep_dir is None:
        if not (SHIPPED_STUDY / "summary.csv").is_file():
            raise SweepError(f"no --sweep given and the shipped study ({SHIPPED_STUDY}) is not here (an "
                             f"installation without the repository's docs/): give a sweep directory with --sweep")
        sweep_dir = SHIPPED_STUDY
    case = case or Path(setup.file).stem
    cube = load_cube(sweep_dir)
    speed_kmh = sc.speed * KMH
    reference = {"quasi_static_Y_Q": g.Y_Q}
    estimate = {}
    if curving:
        from railmodel.curving import curving_estimate

        estimate = curving_estimate(setup)
        reference["curving_Y_Q"] = estimate["curving_Y_Q"]
    bases = {}
    for basis, variable in DMC_BASES.items():
        quotient = reference.get(DMC_REFERENCE[basis])
        if quotient is None:
            note = (estimate.get("curving_note") if curving else "not computed (railmodel assess --curving)")
            bases[basis] = {"dmc": None, "dmc_method": None, "dmc_runs": [], "estimated_dynamic_quotient": None,
                            "dmc_note": f"no steady-curving estimate: {note}"}
            continue
        try:
            est = dmc_from_sweep(cube, case, coupler, speed_kmh, coefficient, variable)
        except SweepError:
            if basis == "wheel":
                raise
            bases[basis] = {"dmc": None, "dmc_method": None, "dmc_runs": [], "estimated_dynamic_quotient": None,
                            "dmc_note": f"the sweep has no {variable} (made before this basis)"}
            continue
        bases[basis] = {"dmc": est.value, "dmc_method": est.method, "dmc_note": est.reason, "dmc_runs": list(est.runs),
                        "estimated_dynamic_quotient": quotient * est.value}
    wheel = bases["wheel"]
    dynamic = wheel["estimated_dynamic_quotient"]
    return {
        "scenario": str(setup.file), "speed_kmh": speed_kmh, "braking": sc.braking_coefficient,
        "traction": sc.traction_coefficient, "coupler": coupler,
        "quasi_static_Y_Q": g.Y_Q,
        "quasi_static_wheel": {"vehicle": g.vehicle, "bogie": g.bogie, "side": g.side, "s_front_m": g.s_front,
                               "coupler_force_N": g.coupler_force,
                               "coupler_angle_deg": float(np.degrees(g.coupler_angle))},
        "nadal_limit": result.nadal_limit, "sweep": str(sweep_dir), "shipped_study": Path(sweep_dir).resolve() == SHIPPED_STUDY,
        "case": case, "dmc": wheel["dmc"], "dmc_method": wheel["dmc_method"], "dmc_note": wheel["dmc_note"],
        "dmc_runs": wheel["dmc_runs"], "estimated_dynamic_Y_Q": dynamic,
        "margin_to_nadal": result.nadal_limit - dynamic,
        "quasi_static_margin_to_nadal": result.nadal_limit - g.Y_Q,
        "bases": bases, "judged_by_nadal": "wheel", **estimate,
    }
