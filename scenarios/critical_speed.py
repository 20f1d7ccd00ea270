"""Critical speed (running stability) of one vehicle on tangent track against its primary longitudinal stiffness.

For each factor on the primary suspension's longitudinal stiffness (the
axle-box springs' x stiffness, which sets the wheelsets' yaw stiffness;
issue 10), the vehicle runs alone, coasting, on a straight track of plain
60E1 rails at 1:40 (S1002 wheels), and the speed is bisected between a stable
and an unstable run, once per amplitude threshold:

    python scenarios/critical_speed.py [--vehicle vehicles/virm_wagon.yaml] [--factors 0.1 0.25 0.5 1 2]
        [--thresholds 0.1 1 4] [--low 50] [--high 400] [--tolerance 4] [--duration 15]
        [--out out/critical_speed] [--json]

Every run starts with all wheelsets ``--shift`` (3 mm) to the left with the
contact table's rigid-contact roll and height (bogie frames and carbody
centred, so the primary lateral springs start deflected), no lateral velocity.
The simulation settings (time step, contact damping, friction, derailment
limits, track model) are those of ``--scenario`` (the curve scenario); the
tangent track written here carries the support blocks of the scenario's
track file, so a scenario on co-running track sections runs on the same
sections here.

Stability criterion: a run is *unstable* when its lateral oscillation has
neither died out nor is dying out at its end: the largest |lateral
displacement| of any wheelset over the last second exceeds the threshold
**and** is at least ``--decay`` (0.9) times that over the second before. A
decaying oscillation (a damped mode, however lightly damped) is stable; a
growing one, or one settled into a limit cycle, is unstable; a derailment or
a solver failure counts as unstable. The thresholds tell the limit cycles
apart: S1002 on 60E1 at 1:40 has its highest equivalent conicity at small
amplitude (about 0.5 at 0.5 mm, 0.34 at 1 mm, 0.18 at 3 mm, 0.15 at 5 mm:
the rolling-radius difference jumps by 0.5 mm within 0.4 mm of the centre),
so above some speed the wheelsets keep a small limit cycle whose amplitude
grows steadily with speed (where the equivalent conicity falls to the
critical conicity of that speed), until it reaches the flange (from 5.1 mm)
and the motion becomes flange-to-flange hunting. Default thresholds:
0.1 mm (any sustained oscillation: the onset of the small limit cycle),
1 mm, and 4 mm (hunting at the flanges: the running-safety instability).
With a finite disturbance the speed found lies between the linear critical
speed (where the centred run loses stability) and the nonlinear one (the
lowest speed of a limit cycle, which the decreasing-speed method of Polach
finds): a 3 mm shift reaches a limit cycle whose basin of attraction comes
within 3 mm of the centre. For reference each run also reports EN 14363's
stability quantity, the largest 2 s sliding RMS of a wheelset's track-shift
force SigmaY, against its limit (SigmaY)lim / 2 = (10 kN + P0 / 3) / 2 (P0
the static axle load, kN); the standard's limit is for track safety, and a
small limit cycle stays far below it.

Bisection: the first run is at ``--check`` (176 km/h = 1.1 x 160 km/h), which
answers the stability question directly and splits the interval; then
``--high`` (if 176 km/h was stable) or ``--low`` (if not) checks that the
interval brackets the critical speed, and the interval is halved until it is
narrower than ``--tolerance``. The critical speed printed is the final
interval's midpoint; the hunting frequency and wavelength are those of the
leading wheelset over the last 2 s of the slowest unstable run. Finished runs
are kept in ``--out`` (one JSON of measures per vehicle, factor, shift,
duration and speed): the bisections of the thresholds share them, and a rerun
computes only the missing ones.
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from railmodel.config import load_scenario
from railmodel.config.loader import read_yaml
from railmodel.config.schema import KMH, SUPPORT_KEYS
from railmodel.model.train import GRAVITY

HERE = Path(__file__).resolve().parent
#: m, station of the vehicle's front bogie pivot at t = 0 (its rear wheelsets then stand at about 30 m)
START_POSITION = 50.0
#: m, margin of straight track beyond the vehicle's end position
TRACK_MARGIN = 100.0
#: Hz, output rate of the runs (the hunting frequencies are 1-10 Hz)
OUTPUT_RATE = 200.0
#: s, window of EN 14363's sliding RMS of SigmaY (the brief's 2 s)
RMS_WINDOW = 2.0


def vehicle_variant(vehicle_file, factor, folder):
    """A copy of a vehicle file whose axle-box springs have their x stiffness multiplied by ``factor``.

    Parameters
    ----------
    vehicle_file : pathlib.Path
        Vehicle YAML (template two_bogie_vehicle).
    factor : float
        Factor on the x stiffness of every ``linear_spring_damper`` of the primary suspension.
    folder : pathlib.Path
        Where the copy goes.

    Returns
    -------
    path : pathlib.Path
        The copy.
    kx : float
        Its primary longitudinal stiffness per axle box, N/m (of the first such element).
    """
    vehicle = read_yaml(vehicle_file)  # the project's reader: 1.2e7 is a number
    springs = [e for e in vehicle["primary_suspension"] if e["template"] == "linear_spring_damper"]
    if not springs:
        raise SystemExit(f"{vehicle_file}: no linear_spring_damper in primary_suspension")
    for element in springs:
        element["stiffness"][0] *= factor
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"{vehicle_file.stem}_kx{factor:g}.yaml"
    target.write_text(yaml.safe_dump(vehicle, sort_keys=False))
    return target, springs[0]["stiffness"][0]


def single_vehicle_train(vehicle_file, folder):
    """A train file of one unbraked vehicle (the shipped coupler files, none used); returns its path."""
    couplers = HERE / "couplers"
    train = {"name": f"one vehicle: {vehicle_file.stem}",
             "vehicles": [{"vehicle": str(vehicle_file), "effort": "none"}],
             "couplers": "scharfenberg",
             "coupler_files": {"scharfenberg": str(couplers / "scharfenberg.yaml"),
                               "buffer_chain": str(couplers / "buffer_chain.yaml")}}
    target = folder / f"train_{vehicle_file.stem}.yaml"
    target.write_text(yaml.safe_dump(train, sort_keys=False))
    return target


def tangent_track(length, folder, support_from):
    """A straight track of ``length`` m, plain 60E1 at 1:40, 1435 mm gauge, with the co-running support blocks
    of the track file ``support_from``; returns its path."""
    track = {"name": f"tangent {length:.0f} m, 60E1 1:40", "gauge": 1.435, "rail_profile": "60E1",
             "rail_inclination": 0.025, "alignment": [{"type": "tangent", "length": float(length)}]}
    blocks = yaml.safe_load(Path(support_from).read_text())
    track.update({key: blocks[key] for key in SUPPORT_KEYS.values() if key in blocks})
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / f"tangent_{length:.0f}m.yaml"
    target.write_text(yaml.safe_dump(track, sort_keys=False))
    return target


def perturbed_run(setup, cs, speed, shift, duration):
    """One coasting run of the scenario's train at ``speed`` m/s, every wheelset started ``shift`` m to the left.

    Assembled by :func:`railmodel.model.assembly.assemble_run` as
    :func:`railmodel.simulation.simulate` assembles its runs, without the
    curving equilibrium and with the initial disturbance
    (:func:`railmodel.model.assembly.shift_wheelsets`: each wheelset moved in its
    track frame with the contact table's rigid-contact roll and axle rise at
    that shift).

    Parameters
    ----------
    setup : railmodel.config.ScenarioSetup
    cs : railmodel.scenario.ContactSetup
    speed, shift, duration : float
        m/s, m, s.

    Returns
    -------
    ds : xarray.Dataset
        The runner's outputs (:func:`railmodel.simulation.outputs_dataset`).
    derailment : railmodel.model.runner.Derailment or None
    wall : float
        Wall time of the run, s.
    """
    from railmodel.model.assembly import assemble_run
    from railmodel.model.runner import DerailmentMonitor, run_dynamic
    from railmodel.scenario import first_flange_contact, flange_height
    from railmodel.simulation import WheelLabels, outputs_dataset

    wall0 = time.perf_counter()
    sim = setup.scenario.simulation
    run = assemble_run(setup.train, setup.track.alignment, cs, START_POSITION, speed, settle=False,
                       wheelset_shift=shift, jacobian=True,
                       track_support=setup.track.config.support_for(sim.track_model))
    mbs, model, contact = run.mbs, run.model, run.contact
    monitor = DerailmentMonitor(first_flange_contact(cs.table) + sim.derailment.lateral_margin,
                                flange_height(cs.wheel_profile), sim.derailment.lift_off_time)
    rec, derailment, _ = run_dynamic(mbs, contact, sim.time_step, duration, OUTPUT_RATE, monitor, cs.wheel_radius,
                                     cs.half_distance)
    ds = outputs_dataset(rec, contact, WheelLabels.of(model.wheelset_index))
    run.release()  # the bisection runs many of these in one process
    return ds, derailment, time.perf_counter() - wall0


def hunting_frequency(t, y):
    """Frequency of an oscillation ``y(t)`` from its mean crossings, Hz (nan with fewer than 3 crossings)."""
    y = y - y.mean()
    i = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    if len(i) < 3:
        return float("nan")
    crossings = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return (len(crossings) - 1) / (2.0 * (crossings[-1] - crossings[0]))


def measures(ds, derailment, speed, axle_load):
    """What the stability verdict of one run is judged on (see the module docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        Outputs of :func:`perturbed_run`.
    derailment : railmodel.model.runner.Derailment or None
    speed : float
        m/s.
    axle_load : float
        Static axle load P0, N.

    Returns
    -------
    dict
        The largest |lateral displacement| of any wheelset (mm) over the last
        second and over the second before, their ratio, the leading
        wheelset's frequency (Hz) and wavelength (m) over the last 2 s, the
        largest 2 s sliding RMS of SigmaY (kN; nan for a run shorter than
        2 s) and its ratio to (SigmaY)lim / 2, the derailment (or None) and
        the simulated time reached, s.
    """
    t = ds["time"].values
    y = ds["wheelset_lateral"].values
    end = t[-1]
    last = np.abs(y[t > end - 1.0]).max(initial=0.0)
    before = np.abs(y[(t > end - 2.0) & (t <= end - 1.0)]).max(initial=0.0)
    frequency = hunting_frequency(t[t > end - 2.0], y[t > end - 2.0, 0])
    h = ds["wheelset_H"].values
    n = int(round(RMS_WINDOW * OUTPUT_RATE))
    rms = float("nan")
    if len(t) > n:
        cumulative = np.cumsum(np.vstack([np.zeros(h.shape[1]), h ** 2]), axis=0)
        rms = float(np.sqrt(((cumulative[n:] - cumulative[:-n]) / n).max()))
    return {"amplitude_last_mm": float(last * 1e3), "amplitude_before_mm": float(before * 1e3),
            "ratio": float(last / before) if before > 0 else float("inf"), "frequency_hz": float(frequency),
            "wavelength_m": float(speed / frequency) if frequency > 0 else float("nan"),
            "sigma_y_rms_kn": rms / 1e3, "sigma_y_rms_over_limit": rms / (0.5 * (10e3 + axle_load / 3.0)),
            "derailment": None if derailment is None else f"{derailment.cause} at {derailment.time:.2f} s",
            "end_time_s": float(end)}


def unstable(result, threshold, decay):
    """The verdict on a run's :func:`measures`: derailed, or not decaying above ``threshold`` mm.

    Not decaying: the last second's amplitude at least ``decay`` times that of the second before.
    """
    return bool(result["derailment"] or (result["amplitude_last_mm"] > threshold and result["ratio"] >= decay))


class Study:
    """Runs of one vehicle variant at the speeds the bisections ask for, cached as JSON in a folder.

    Parameters
    ----------
    setup : railmodel.config.ScenarioSetup
        Scenario with the one-vehicle train and the tangent track.
    cs : railmodel.scenario.ContactSetup
    folder : pathlib.Path
        Cache of finished runs.
    shift, duration : float
        Initial lateral shift of the wheelsets, m, and simulated time per run, s.
    """

    def __init__(self, setup, cs, folder, shift, duration):
        self.setup, self.cs, self.folder, self.shift, self.duration = setup, cs, folder, shift, duration
        self.axle_load = setup.train.vehicles[0].mass * GRAVITY / 4.0
        self.runs = {}

    def run(self, kmh):
        """The :func:`measures` of the run at ``kmh`` km/h (computed, or read back from the cache).

        Prints one line per speed the first time it is asked for.
        """
        if kmh in self.runs:
            return self.runs[kmh]
        path = self.folder / f"v{kmh:.2f}.json"
        if path.exists():
            result = json.loads(path.read_text())
        else:
            speed = kmh / KMH
            ds, derailment, wall = perturbed_run(self.setup, self.cs, speed, self.shift, self.duration)
            result = measures(ds, derailment, speed, self.axle_load)
            result.update(speed_kmh=kmh, wall_s=wall)
            path.write_text(json.dumps(result, indent=1) + "\n")
        self.runs[kmh] = result
        print(f"  {kmh:7.2f} km/h: amplitude {result['amplitude_before_mm']:.3f} -> "
              f"{result['amplitude_last_mm']:.3f} mm (ratio {result['ratio']:.2f}), {result['frequency_hz']:.2f} Hz, "
              f"SigmaY rms {result['sigma_y_rms_kn']:.1f} kN ({result['sigma_y_rms_over_limit']:.2f} of limit/2), "
              f"wall {result['wall_s']:.0f} s" + (f", {result['derailment']}" if result["derailment"] else ""),
              file=sys.stderr, flush=True)
        return result

    def critical_speed(self, low, high, check, tolerance, threshold, decay):
        """Bisect the critical speed, km/h, by the verdict :func:`unstable`, starting with ``check``.

        Parameters
        ----------
        low, high, check, tolerance : float
            Speed interval, first speed and final interval width, km/h.
        threshold, decay : float
            Of :func:`unstable`: amplitude threshold, mm, and least ratio of a not decaying oscillation.

        Returns
        -------
        dict
            ``stable_at_check`` (bool), ``critical_kmh`` (the final
            interval's midpoint; nan if outside [low, high]), ``bracket``
            ([stable, unstable] km/h; an end None if no run was stable or
            unstable), and the frequency and wavelength of the slowest
            unstable run.
        """

        def fails(kmh):
            return unstable(self.run(kmh), threshold, decay)

        stable_at_check = not fails(check)
        lo, hi = (check, high) if stable_at_check else (low, check)
        if stable_at_check and not fails(high):
            lo, hi = high, None
        elif not stable_at_check and fails(low):
            lo, hi = None, low
        while lo is not None and hi is not None and hi - lo > tolerance:
            mid = round(0.5 * (lo + hi), 2)
            if fails(mid):
                hi = mid
            else:
                lo = mid
        slowest = self.runs[hi] if hi is not None else {}
        return {"stable_at_check": stable_at_check,
                "critical_kmh": 0.5 * (lo + hi) if lo is not None and hi is not None else float("nan"),
                "bracket": [lo, hi], "frequency_hz": slowest.get("frequency_hz", float("nan")),
                "wavelength_m": slowest.get("wavelength_m", float("nan"))}


def bracket_text(bracket):
    """``[stable, unstable]`` km/h as text: ``"187.6-191.5"``, ``">400"``, ``"<50"``."""
    lo, hi = bracket
    if hi is None:
        return f">{lo:g}"
    if lo is None:
        return f"<{hi:g}"
    return f"{lo:.1f}-{hi:.1f}"


def main(argv=None):
    """Command line: bisect the critical speed for each factor and criterion, print the table (or JSON)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vehicle", type=Path, default=HERE / "vehicles" / "virm_wagon.yaml", help="vehicle YAML")
    ap.add_argument("--factors", type=float, nargs="+", default=[0.1, 0.25, 0.5, 1.0, 2.0],
                    help="factors on the primary longitudinal stiffness")
    ap.add_argument("--scenario", type=Path, default=HERE / "curve_braking.yaml",
                    help="scenario giving the simulation settings and friction")
    ap.add_argument("--low", type=float, default=50.0, help="lower end of the speed interval, km/h")
    ap.add_argument("--high", type=float, default=400.0, help="upper end of the speed interval, km/h")
    ap.add_argument("--check", type=float, default=176.0, help="speed to answer 'stable?' at, km/h (1.1 x 160)")
    ap.add_argument("--tolerance", type=float, default=4.0, help="width of the final speed interval, km/h")
    ap.add_argument("--duration", type=float, default=15.0, help="simulated time per run, s")
    ap.add_argument("--shift", type=float, default=3e-3, help="initial lateral shift of the wheelsets, m")
    ap.add_argument("--thresholds", type=float, nargs="+", default=[0.1, 1.0, 4.0],
                    help="amplitude thresholds over the last second, mm: one critical speed each")
    ap.add_argument("--decay", type=float, default=0.9,
                    help="least ratio of the last second's amplitude to the one before for 'not decaying'")
    ap.add_argument("--out", type=Path, default=Path("out") / "critical_speed", help="cache of finished runs")
    ap.add_argument("--json", action="store_true", help="print the table as JSON")
    args = ap.parse_args(argv)
    if not args.low < args.check < args.high:
        ap.error("need --low < --check < --high")
    if args.duration < 2.0 * RMS_WINDOW:
        ap.error(f"--duration must be at least {2.0 * RMS_WINDOW:g} s")

    from railmodel.scenario import contact_setup

    vehicle_file, args.out = args.vehicle.resolve(), args.out.resolve()
    travel = args.high / KMH * args.duration
    track = tangent_track(100.0 * math.ceil((START_POSITION + travel + TRACK_MARGIN) / 100.0), args.out,
                          load_scenario(args.scenario).track.file)
    rows, cs = [], None
    for factor in args.factors:
        folder = args.out / vehicle_file.stem / f"kx{factor:g}_shift{args.shift * 1e3:g}mm_{args.duration:g}s"
        variant, kx = vehicle_variant(vehicle_file, factor, folder)
        setup = load_scenario(args.scenario, braking_coefficient=0.0, traction_coefficient=0.0,
                              train=str(single_vehicle_train(variant, folder)), track=str(track))
        if cs is None:  # one table for every variant: the same wheelset and rails
            cs = contact_setup(setup)
        print(f"{vehicle_file.stem}, primary kx x {factor:g} = {kx:.3g} N/m:", file=sys.stderr, flush=True)
        study = Study(setup, cs, folder, args.shift, args.duration)
        for threshold in args.thresholds:
            row = study.critical_speed(args.low, args.high, args.check, args.tolerance, threshold, args.decay)
            row.update(factor=factor, kx_n_m=kx, threshold_mm=threshold)
            rows.append(row)
        for row in rows[-len(args.thresholds):]:
            row.update(runs=len(study.runs), wall_s=sum(r["wall_s"] for r in study.runs.values()),
                       sweep=[study.runs[v] for v in sorted(study.runs)])
    if args.json:
        print(json.dumps({"vehicle": str(vehicle_file), "check_kmh": args.check, "rows": rows}, indent=1))
        return
    print(f"{vehicle_file.name}: critical speed on tangent track (60E1 1:40, S1002), wheelsets started "
          f"{args.shift * 1e3:g} mm off centre, {args.duration:g} s runs, bisected to {args.tolerance:g} km/h; "
          f"unstable = amplitude over the last second > threshold and >= {args.decay:g} x the second before")
    print(f"{'factor':>6}  {'kx N/m':>8}  {'threshold mm':>12}  {'v_crit km/h':>11}  {'bracket km/h':>12}  "
          f"{f'stable {args.check:g}':>10}  {'f Hz':>5}  {'L m':>5}  {'runs':>4}  {'wall s':>6}")
    for r in rows:
        print(f"{r['factor']:6g}  {r['kx_n_m']:8.3g}  {r['threshold_mm']:12g}  {r['critical_kmh']:11.1f}  "
              f"{bracket_text(r['bracket']):>12}  {'yes' if r['stable_at_check'] else 'no':>10}  "
              f"{r['frequency_hz']:5.2f}  {r['wavelength_m']:5.1f}  {r['runs']:4d}  {r['wall_s']:6.0f}")


if __name__ == "__main__":
    main()
