"""The DMC tables of a stored sweep and the quick assessment (docs/method.md section 7)."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from railmodel.config.schema import KMH
from railmodel.errors import SweepError
from railmodel.sweep.grid import run_key
from railmodel.sweep.store import load_cube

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


SHIPPED_STUDY = Path(__file__).resolve().parents[2] / "docs" / "study"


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
    unloading = _unloading_estimate(result.unloading, cube, case, coupler, speed_kmh, coefficient)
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
        "unloading": unloading,
    }


def _unloading_estimate(quasi_static, cube, case, coupler, speed_kmh, coefficient):
    """The quasi-static wheel unloading times the sweep's dmc_unloading, against EN 14363's 60 %."""
    from railmodel.evaluation import UNLOADING_LIMIT

    out = {"quasi_static": quasi_static, "limit": UNLOADING_LIMIT, "dmc": None, "dmc_method": None,
           "estimated": None, "margin": None}
    try:
        est = dmc_from_sweep(cube, case, coupler, speed_kmh, coefficient, "dmc_unloading")
    except SweepError:
        return dict(out, dmc_note="the sweep has no dmc_unloading (made before the quasi-static unloading)")
    estimated = quasi_static * est.value
    return dict(out, dmc=est.value, dmc_method=est.method, dmc_note=est.reason, estimated=estimated,
                margin=UNLOADING_LIMIT - estimated)
