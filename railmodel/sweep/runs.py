"""One run of a sweep: its scenario, the dynamic run and its record."""

import functools
import os
import traceback
from dataclasses import asdict
from datetime import datetime, timezone
from pathlib import Path

from railmodel.config.schema import KMH
from railmodel.files import atomic_path
from railmodel.scenario import effort_overrides
from railmodel.sweep.grid import case_name, run_key

#: per-patch outputs kept in a sweep's run files (the tread / flange share of the load); the others are
#: left out to keep a 10 s run near 13 MB (``railmodel simulate --out`` writes everything)
KEEP_PATCH_OUTPUTS = ("patch_normal_force",)


@functools.lru_cache(maxsize=None)
def train_efforts(scenario_path, wagons=None, locomotive=None):
    """The effort kinds (``braking``, ``traction``, ``none``) of a scenario's train (or its variant); loaded once
    per process."""
    from railmodel.config.loader import load_model, load_train, resolve
    from railmodel.config.schema import Scenario

    scenario = load_model(scenario_path, Scenario)
    return frozenset(load_train(resolve(scenario_path, scenario.train), None, wagons, locomotive).efforts)


def load_run_scenario(scenario_path, speed_kmh, braking, coupler, radius=None, wagons=None, locomotive=None,
                      crossing_ratio=None):
    """The scenario of one run with its speed, effort coefficient and coupler kind replaced.

    ``radius`` (m), ``crossing_ratio``, ``wagons``, ``locomotive``: the
    variant of its track and train (:func:`railmodel.config.load_scenario`);
    the effort coefficient goes to the variant's powered vehicle (traction
    for a pushing one).
    """
    from railmodel.config import load_scenario

    efforts = train_efforts(str(scenario_path), wagons, locomotive)
    return load_scenario(scenario_path, radius=radius, crossing_ratio=crossing_ratio, wagons=wagons,
                         locomotive=locomotive, speed=speed_kmh / KMH, coupler=coupler,
                         **effort_overrides(efforts, braking))


def run_one(scenario_path, speed_kmh, braking, coupler, duration, out_dir, radius=None, wagons=None,
            locomotive=None, crossing_ratio=None):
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
    radius, wagons, locomotive, crossing_ratio : optional
        The run's variant of the track and train (:func:`load_run_scenario`).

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

    setup = load_run_scenario(scenario_path, speed_kmh, braking, coupler, radius, wagons, locomotive, crossing_ratio)
    result = simulate(setup, duration=duration)
    ds = result.dataset
    ds = ds.drop_vars([v for v in ds.data_vars if v.startswith("patch_") and v not in KEEP_PATCH_OUTPUTS])
    encoding = {v: {"dtype": "float32"} for v in ds.data_vars if ds[v].dtype.kind == "f"}
    name = run_key(case_name(scenario_path, radius, wagons, locomotive, crossing_ratio), coupler, speed_kmh,
                   braking) + ".nc"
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

    first = {}  # one per scenario and turnout geometry: each has its own contact table
    for s in specs:
        first.setdefault((s.scenario, s.crossing_ratio, s.radius_m if s.crossing_ratio else None), s)
    for spec in first.values():
        setup = load_run_scenario(spec.scenario, spec.speed_kmh, spec.braking, spec.coupler, **spec.variant)
        simulate(setup, duration=2 * setup.scenario.simulation.time_step, curving=False)


run_one.warm_up = warm_up


def run_status(summary):
    """``ok``, ``derailed`` or ``diverged`` (solver failure) from a run summary."""
    if not summary.get("derailed"):
        return "ok"
    cause = (summary.get("derailment") or {}).get("cause", "")
    return "diverged" if cause == "solver failure" else "derailed"


def _worker_threads():
    """numba's threads as ``RAILMODEL_THREADS`` asks (a local cluster's workers, railmodel.sweep.executor)."""
    import numba

    asked = int(os.environ.get("RAILMODEL_THREADS", "0") or 0)
    if asked > 0:
        numba.set_num_threads(min(asked, numba.get_num_threads()))


def execute(spec, runs_dir, run_fn=None):
    """Run one spec on a worker: the run's record (spec, status, summary or error). Never raises on a run error."""
    import time

    run_fn = run_fn or run_one
    _worker_threads()
    t0 = time.perf_counter()
    try:
        summary = run_fn(spec.scenario, spec.speed_kmh, spec.braking, spec.coupler, spec.duration, str(runs_dir),
                         **spec.variant)
        status, error = run_status(summary), None
    except Exception as err:  # a failing run is a result of the sweep, not its end
        summary, status = None, "failed"
        error = f"{type(err).__name__}: {err}\n" + "".join(traceback.format_exception(err)[-6:])
    return {"key": spec.key, "spec": asdict(spec), "status": status, "error": error, "summary": summary,
            "worker_wall_s": time.perf_counter() - t0,
            "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")}
