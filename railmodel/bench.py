"""Benchmarks behind ``railmodel bench ...``.

``contact``: the wheel-rail forces of all 64 wheels (32 wheelsets) of the
8-vehicle train in one call of the compiled run-time kernel
(:func:`railmodel.contact.wheelset.train_contact_nb`: contact table
interpolated, multi-Hertzian normal contact, creepages and FASTSIM on the
production grid), against the same computation in plain numpy.

``tables``: a scenario's contact table built from an empty cache, on the
processors offered (first with numba's cache empty too, as on a fresh
machine, then with the kernels compiled), against the same build in one
process.
"""

import os
import shutil
import tempfile
import dataclasses
import time
from unittest import mock

import numpy as np

from railmodel.contact.fastsim import fastsim_numpy
from railmodel.contact.geometry import WheelRailPair
from railmodel.contact.tables import FIELD as TF
from railmodel.contact.tables import build_contact_table
from railmodel.contact.wheelset import (
    FASTSIM_GRID, N_PATCH_FIELDS, ContactMaterial, law_params, train_contact_nb, wheelset_orientation,
)
from railmodel.profiles import load_profile

#: wheelsets of the study's train: 8 vehicles x 4 (docs/method.md section 2)
TRAIN_WHEELSETS = 32


def benchmark_states(table, n=TRAIN_WHEELSETS, speed=40 / 3.6, shift_max=0.008, approach=1e-4,
                     yaw_max=0.005, seed=1):
    """Wheelset states spread over tread and flange contact.

    Lateral shifts evenly over ``+-shift_max`` (flange contact begins near
    6.3 mm for S1002/60E1), yaw uniformly random within ``+-yaw_max``, the
    roll of the rigid-contact state and an axle ``approach`` below it,
    forward ``speed`` with the rolling spin ``V / r0``, small random lateral
    and vertical velocities and yaw rates.

    Returns
    -------
    s, lateral, vertical : ndarray (n,)
    A : ndarray (n, 3, 3)
    v, w : ndarray (n, 3)
    """
    rng = np.random.default_rng(seed)
    lateral = np.linspace(-shift_max, shift_max, n)
    yaw = rng.uniform(-yaw_max, yaw_max, n)
    roll = np.interp(lateral, table.shift, table.roll[0])
    height = np.interp(lateral, table.shift, table.height[0])
    vertical = table.wheel_radius + height - approach
    A = np.stack([wheelset_orientation(p, r) for p, r in zip(yaw, roll)])
    v = np.column_stack([np.full(n, speed), rng.normal(0, 0.02, n), rng.normal(0, 0.005, n)])
    w = speed / table.wheel_radius * A[:, :, 1]
    w[:, 2] += rng.normal(0, 0.01, n)
    return np.zeros(n), lateral, vertical, A, v, w


def train_contact_numpy(table, material, s, lateral, vertical, A, v, w):
    """The computation of :func:`railmodel.contact.wheelset.train_contact_nb` in plain numpy.

    Vectorised over wheelsets and patches (FASTSIM by
    :func:`railmodel.contact.fastsim.fastsim_numpy`); the baseline of the
    benchmark's speed-up and a cross-check of the compiled kernel. Track
    position ``s`` must lie at the table's first station (plain track).

    Returns
    -------
    force, moment : ndarray (n, 3)
        Resultant force of the rails on each wheelset and its moment about
        the wheelset centre, track axes.
    """
    n = lateral.size
    u = np.clip((lateral - table.shift[0]) / (table.shift[1] - table.shift[0]), 0, table.shift.size - 1)
    j = np.minimum(u.astype(int), table.shift.size - 2)
    t = (u - j)[:, None, None, None]
    z = (1 - t) * table.zones[0, j] + t * table.zones[0, j + 1]  # (n, 2, 2, nf)
    roll0 = np.interp(lateral, table.shift, table.roll[0])
    h0 = np.interp(lateral, table.shift, table.height[0])
    yaw = np.arctan2(-A[:, 0, 1], np.hypot(A[:, 1, 1], A[:, 2, 1]))
    roll = np.arctan2(A[:, 2, 1], A[:, 1, 1])
    sg = np.array([1.0, -1.0])[None, :, None]
    gamma, rad = z[..., TF["contact_angle"]], z[..., TF["rolling_radius"]]
    tg = np.tan(gamma)
    arm = z[..., TF["y_contact"]] - sg * lateral[:, None, None]
    c = arm - rad * tg
    height = vertical - table.wheel_radius
    gap = (z[..., TF["gap"]] + (height - h0)[:, None, None]
           + c * (sg * (roll - roll0)[:, None, None] + 0.5 * tg * yaw[:, None, None] ** 2))
    delta = np.clip(-gap * np.cos(gamma), 0.0, None)
    r = np.stack([-sg * yaw[:, None, None] * c, sg * z[..., TF["y_contact"]] - lateral[:, None, None],
                  z[..., TF["z_contact"]] + 0.5 * gap - vertical[:, None, None]], axis=-1)
    normal = np.stack([np.zeros_like(gamma), -sg * np.sin(gamma), np.cos(gamma)], axis=-1)
    e_y = np.stack([np.zeros_like(gamma), np.cos(gamma), sg * np.sin(gamma)], axis=-1)
    vp = v[:, None, None, :] + np.cross(w[:, None, None, :], r)
    speed = np.maximum(np.abs(v[:, 0]), material.min_speed)[:, None, None]
    xi, eta = vp[..., 0] / speed, np.sum(vp * e_y, axis=-1) / speed
    spin = np.sum(w[:, None, None, :] * normal, axis=-1) / speed
    rate = -np.sum(vp * normal, axis=-1)
    sd = np.sqrt(delta)
    N = np.clip(z[..., TF["hertz_k"]] * delta * sd * (1 + material.damping * rate), 0.0, None)
    a, b = z[..., TF["hertz_ca"]] * sd, z[..., TF["hertz_cb"]] * sd
    shape = N.shape
    Fx, Fy, Mz = fastsim_numpy(a.ravel(), b.ravel(), N.ravel(), xi.ravel(), eta.ravel(), spin.ravel(),
                               material.shear_modulus, material.poisson_ratio, material.friction,
                               *material.grid)
    Fx, Fy, Mz = Fx.reshape(shape), Fy.reshape(shape), Mz.reshape(shape)
    e_x = np.array([1.0, 0.0, 0.0])
    F = Fx[..., None] * e_x + Fy[..., None] * e_y + N[..., None] * normal
    M = np.cross(r, F) + Mz[..., None] * normal
    return F.reshape(n, 4, 3).sum(axis=1), M.reshape(n, 4, 3).sum(axis=1)


def _median_time(fn, repeats, inner):
    """Median wall time of ``fn()`` over ``repeats`` batches of ``inner`` calls, s."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return float(np.median(times))


def contact_benchmark(wheelsets=TRAIN_WHEELSETS, repeats=31, inner=200, material=None):
    """Time the run-time contact kernel for all wheels of the train.

    Parameters
    ----------
    wheelsets : int
        Number of wheelsets (2 wheels each).
    repeats, inner : int
        Median over ``repeats`` batches of ``inner`` calls.
    material : ContactMaterial, optional

    Returns
    -------
    dict
        ``us_per_eval`` (median, microseconds per evaluation of all wheels),
        ``wheels``, ``grid``, ``patches_in_contact``, ``numpy_us_per_eval``,
        ``speedup``, ``max_force_difference_N`` (compiled vs numpy), ``table``,
        and the same states with the Kik-Piotrowski normal contact:
        ``kik_piotrowski_us_per_eval`` and ``kik_piotrowski_ratio`` (over the
        multi-Hertzian law's time).
    """
    material = material or ContactMaterial()
    pair = WheelRailPair(load_profile("S1002"), load_profile("60E1"))
    table = build_contact_table(pair, E_star=material.contact_modulus)
    params = law_params(table, material)
    s, lat, vert, A, v, w = benchmark_states(table, wheelsets)
    force, moment = np.zeros((wheelsets, 3)), np.zeros((wheelsets, 3))
    patches = np.zeros((wheelsets, 2, table.zones.shape[3], N_PATCH_FIELDS))

    def compiled():
        train_contact_nb(params, s, lat, vert, A, v, w, force, moment, patches)

    compiled()  # compile / load from numba's cache
    t_nb = _median_time(compiled, repeats, inner)
    F_np, _ = train_contact_numpy(table, material, s, lat, vert, A, v, w)
    t_np = _median_time(lambda: train_contact_numpy(table, material, s, lat, vert, A, v, w),
                        max(5, repeats // 4), max(1, inner // 50))
    in_contact = patches[..., 0] > 0
    strip_params = law_params(table, dataclasses.replace(material, normal_contact="kik_piotrowski"))
    strip_force, strip_moment, strip_patches = np.zeros_like(force), np.zeros_like(moment), np.zeros_like(patches)

    def strips():  # its own outputs: the compiled Hertz law's are compared with numpy's below
        train_contact_nb(strip_params, s, lat, vert, A, v, w, strip_force, strip_moment, strip_patches)

    strips()
    t_kp = _median_time(strips, repeats, max(1, inner // 4))
    return {
        "us_per_eval": t_nb * 1e6,
        "wheels": 2 * wheelsets,
        "grid": list(material.grid),
        "patches_in_contact": int(in_contact.sum()),
        "two_point_wheels": int((in_contact.sum(axis=2) == 2).sum()),
        "numpy_us_per_eval": t_np * 1e6,
        "speedup": t_np / t_nb,
        "max_force_difference_N": float(np.abs(F_np - force).max()),
        "table": table.description,
        "kik_piotrowski_us_per_eval": t_kp * 1e6,
        "kik_piotrowski_ratio": t_kp / t_nb,
    }


def table_benchmark(scenario):
    """Time the build of a scenario's contact table with an empty table cache.

    Parameters
    ----------
    scenario : str or Path
        Scenario YAML; its table is :func:`railmodel.scenario.contact_setup`'s.

    Returns
    -------
    dict
        ``fresh_wall_s`` (the build on :func:`railmodel.contact.tables.table_workers`
        processes, numba's cache empty as well: the kernels compile in every
        worker), ``wall_s`` (the same with the kernels compiled),
        ``serial_wall_s`` (one process), ``speedup`` (serial over parallel),
        ``workers``, ``stations``, ``shifts``, ``poses``, ``ms_per_pose``
        (parallel, wall per pose), ``table``.
    """
    from railmodel.config import load_scenario
    from railmodel.contact.tables import table_workers
    from railmodel.scenario import contact_setup

    setup = load_scenario(scenario)
    walls = {}
    with tempfile.TemporaryDirectory() as fresh:
        for name, env in (("fresh", {}), ("parallel", {}), ("serial", {"RAILMODEL_TABLE_WORKERS": "1"})):
            with tempfile.TemporaryDirectory() as tmp:
                root = fresh if name == "fresh" else tmp
                kernels = os.path.join(fresh, "numba")  # compiled by the fresh build's workers, if it had any
                if name != "fresh" and os.path.isdir(kernels):  # an empty table cache, the kernels compiled
                    shutil.copytree(kernels, os.path.join(tmp, "numba"))
                with mock.patch.dict(os.environ, {"RAILMODEL_CACHE_DIR": root, **env}):
                    t0 = time.perf_counter()
                    table = contact_setup(setup).table
                    walls[name] = time.perf_counter() - t0
    poses = table.zones.shape[0] * table.zones.shape[1]
    return {
        "fresh_wall_s": walls["fresh"], "wall_s": walls["parallel"], "serial_wall_s": walls["serial"],
        "speedup": walls["serial"] / walls["parallel"], "workers": min(table_workers(), len(table.station)),
        "stations": len(table.station), "shifts": len(table.shift), "poses": poses,
        "ms_per_pose": walls["parallel"] / poses * 1e3, "table": table.description,
    }


__all__ = ["contact_benchmark", "table_benchmark", "train_contact_numpy", "benchmark_states", "FASTSIM_GRID"]
