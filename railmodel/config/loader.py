"""Loading YAML data files into validated, frozen models, with paths resolved.

Every problem is reported as one :class:`railmodel.errors.ConfigError` that
names the file, the key path (``carbody.mass``, ``vehicles[1].effort``) and
what was expected. Only ``yaml.safe_load`` is used.
"""

import json
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional

import numpy as np
import yaml
from pydantic import TypeAdapter, ValidationError

import railmodel.config.schema as schema  # the module, not the package (no import cycle)
from railmodel.errors import ConfigError, RailmodelError, TrackError
from railmodel.track import Alignment, Turnout, turnout_1_in_9


def _key_path(loc):
    parts = []
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        else:
            parts.append(("." if parts else "") + str(item))
    return "".join(parts)


def _expected(err):
    msg = err["msg"]
    if err["type"] == "extra_forbidden":
        return "unknown key"
    if err["type"] == "missing":
        return "list too short: value missing" if isinstance(err["loc"][-1], int) else "missing key"
    if "input" in err and err["type"] not in ("value_error",):
        return f"{msg} (got {err['input']!r})"
    return msg.removeprefix("Value error, ")


class _Loader(yaml.SafeLoader):
    """Safe loader that also reads ``2.0e4`` and ``1e5`` as floats (YAML 1.1 reads strings).

    Rail profile names such as ``60E1`` stay strings: an exponent without a
    decimal point must be written with a lower-case ``e`` to count as a number.
    """


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*\.[0-9_]*[eE]|[0-9][0-9_]*e)[-+]?[0-9]+$"),
    list("-+0123456789"),
)


def read_yaml(path):
    """Safe-load one YAML file into a mapping; syntax errors name file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise ConfigError(path, "", f"cannot read file ({err.strerror})") from None
    try:
        data = yaml.load(text, Loader=_Loader)  # a SafeLoader
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        raise ConfigError(path, where, f"not valid YAML: {getattr(err, 'problem', err)}") from None
    if not isinstance(data, dict):
        raise ConfigError(path, "", "expected a mapping of keys at the top level")
    return data


def _validate(path, adapter, data):
    """Validate ``data`` read from ``path``; pydantic errors become one ConfigError."""
    try:  # through JSON: strict types, but YAML lists are accepted as tuples
        return adapter.validate_json(json.dumps(data, default=str))
    except ValidationError as err:
        errors = err.errors()
        for e in errors:  # tagged unions put the tag into the path: drop it
            e["loc"] = tuple(item for item in e["loc"] if item not in schema.UNION_TAGS)
        lines = [f"{_key_path(e['loc']) or '(top level)'}: {_expected(e)}" for e in errors[1:]]
        more = ("; also " + "; ".join(lines)) if lines else ""
        raise ConfigError(path, _key_path(errors[0]["loc"]), _expected(errors[0]) + more) from None


def load_model(path, model, overrides=None):
    """Read ``path`` and validate it against ``model`` (a pydantic model or union).

    ``overrides`` replace top-level keys before validation, so values given on
    the command line are checked exactly like values in the file.
    """
    data = read_yaml(path)
    data.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return _validate(path, TypeAdapter(model), data)


def resolve(base_file, relative):
    """Path ``relative`` as written in ``base_file``, resolved against its folder."""
    return (Path(base_file).parent / relative).resolve()


def _existing(base_file, key, relative):
    path = resolve(base_file, relative)
    if not path.exists():
        raise ConfigError(base_file, key, f"file not found: {relative} (looked at {path})")
    return path


@dataclass(frozen=True)
class TrainSetup:
    """A train with vehicles expanded in order and one coupler per vehicle pair."""

    name: str
    vehicles: tuple  # schema.Vehicle, front to rear
    efforts: tuple  # "braking" | "traction" | "none" per vehicle
    couplers: tuple  # schema coupler model per pair (len = vehicles - 1)
    file: Path


@dataclass(frozen=True)
class TrackSetup:
    """A track file with its centre-line built (and the turnout's metadata, if any)."""

    config: schema.Track
    alignment: Alignment
    turnout: Optional[Turnout]
    file: Path


@dataclass(frozen=True)
class ScenarioSetup:
    scenario: schema.Scenario
    train: TrainSetup
    track: TrackSetup
    file: Path

    def with_simulation(self, **changes):
        """This setup with keys of its ``simulation`` block replaced by ``changes`` (not validated again)."""
        simulation = self.scenario.simulation.model_copy(update=changes)
        return replace(self, scenario=self.scenario.model_copy(update={"simulation": simulation}))


def _check_curve_radius(path, train, track):
    """The track's sharpest curve against the minimum curve radius of every vehicle of the train."""
    s = np.arange(0.0, track.alignment.length, 0.5)
    curvature = float(np.max(np.abs(track.alignment.curvature(s)))) if s.size else 0.0
    if curvature == 0.0:
        return
    for vehicle in {v.name: v for v in train.vehicles}.values():
        limit = vehicle.geometry.minimum_curve_radius
        if 1.0 / curvature < limit * (1 - 1e-9):
            raise ConfigError(path, "track", f"the track's sharpest curve, R {1.0 / curvature:.1f} m "
                                             f"({track.file.name}), is below the minimum curve radius "
                                             f"{limit:g} m of vehicle {vehicle.name!r}")


def detailed_range(simulation, n_vehicles):
    """First and one past the last vehicle modelled in full (``simulation.detailed_vehicles``), train order."""
    if simulation.detailed_vehicles is None:
        return simulation.first_detailed_vehicle, n_vehicles
    return simulation.first_detailed_vehicle, simulation.first_detailed_vehicle + simulation.detailed_vehicles


def _check_detailed_vehicles(path, simulation, train):
    """A hybrid train's detailed block against its length, and every longitudinal vehicle's running resistance."""
    first, end = detailed_range(simulation, len(train.vehicles))
    if simulation.detailed_vehicles is None:
        if first:
            raise ConfigError(path, "simulation.first_detailed_vehicle", "needs simulation.detailed_vehicles (how "
                                                                         "many vehicles from it are in full)")
        return
    if end > len(train.vehicles):
        raise ConfigError(path, "simulation.detailed_vehicles", f"vehicles {first} to {end - 1} modelled in full, but "
                                                                f"the train {train.file.name} has "
                                                                f"{len(train.vehicles)} (0 to {len(train.vehicles) - 1})")
    for i, vehicle in enumerate(train.vehicles):
        if not first <= i < end and vehicle.running_resistance is None:
            raise ConfigError(path, "simulation.detailed_vehicles",
                              f"vehicle {i} ({vehicle.name!r}) is modelled longitudinally and its file needs a "
                              f"'running_resistance' block (Davis and curving resistance)")


def load_vehicle(path):
    return load_model(path, schema.Vehicle)


def load_coupler(path):
    return load_model(path, schema.Coupler)


#: positions of a train's locomotive in a variant (:func:`load_train`), and the effort it exerts there
LOCOMOTIVE_POSITIONS = {"front": "braking", "rear": "traction"}


def _number(value):
    """Whether a variant's value is a real number (not a bool)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def train_variant(path, train, wagons=None, locomotive=None):
    """A train file's vehicle entries with another number of wagons or the locomotive at the other end.

    ``wagons``: the ``repeat`` of the train's one entry of unpowered
    vehicles (``effort: none``). ``locomotive``: ``front`` puts the one
    powered entry first, braking; ``rear`` last, in traction, pushing the
    wagons (docs/method.md section 8). A train the variant cannot be made
    of is a :class:`ConfigError` naming the file.
    """
    entries = list(train.vehicles)
    if wagons is not None:
        if isinstance(wagons, bool) or not isinstance(wagons, int) or wagons < 1:
            raise ConfigError(path, "vehicles", f"a wagon count must be a whole number >= 1, got {wagons!r}")
        unpowered = [i for i, e in enumerate(entries) if e.effort == "none"]
        if len(unpowered) != 1:
            raise ConfigError(path, "vehicles", f"a wagon count needs exactly one entry of wagons (effort: none), "
                                                f"the train has {len(unpowered)}")
        entries[unpowered[0]] = entries[unpowered[0]].model_copy(update={"repeat": wagons})
    if locomotive is not None:
        if locomotive not in LOCOMOTIVE_POSITIONS:
            raise ConfigError(path, "vehicles", f"locomotive position {locomotive!r}: expected "
                                                f"{' or '.join(LOCOMOTIVE_POSITIONS)}")
        powered = [i for i, e in enumerate(entries) if e.effort != "none"]
        if len(powered) != 1 or entries[powered[0]].repeat != 1 or powered[0] not in (0, len(entries) - 1):
            raise ConfigError(path, "vehicles", "a locomotive position needs one powered vehicle (effort: braking "
                                                "or traction, repeat 1) at one end of the train")
        loco = entries.pop(powered[0]).model_copy(update={"effort": LOCOMOTIVE_POSITIONS[locomotive]})
        entries = [loco] + entries if locomotive == "front" else entries + [loco]
    return train.model_copy(update={"vehicles": entries})


def load_train(path, coupler_kind=None, wagons=None, locomotive=None):
    """Load a train; ``coupler_kind`` (if given) replaces every coupler of the file.

    ``wagons`` and ``locomotive``: a variant of the file's train (:func:`train_variant`).
    """
    path = Path(path)
    train = load_model(path, schema.Train)
    if wagons is not None or locomotive is not None:
        train = train_variant(path, train, wagons, locomotive)
    vehicles, efforts, cache = [], [], {}
    for i, entry in enumerate(train.vehicles):
        vpath = _existing(path, f"vehicles[{i}].vehicle", entry.vehicle)
        vehicle = cache.get(vpath) or cache.setdefault(vpath, load_vehicle(vpath))
        vehicles += [vehicle] * entry.repeat
        efforts += [entry.effort] * entry.repeat
    n_pairs = len(vehicles) - 1
    if coupler_kind is not None:
        kinds = [coupler_kind] * n_pairs
    elif isinstance(train.couplers, str):
        kinds = [train.couplers] * n_pairs
    else:
        kinds = list(train.couplers)
        if len(kinds) != n_pairs:
            raise ConfigError(path, "couplers", f"expected one coupler kind per vehicle pair ({n_pairs}), got {len(kinds)}")
    couplers = []
    for kind in kinds:
        if kind not in train.coupler_files:
            raise ConfigError(path, "coupler_files", f"no file given for coupler kind '{kind}'")
        cpath = _existing(path, f"coupler_files.{kind}", train.coupler_files[kind])
        coupler = cache.get(cpath) or cache.setdefault(cpath, load_coupler(cpath))
        if coupler.kind != kind:
            raise ConfigError(cpath, "kind", f"expected '{kind}' as named in {path}, got '{coupler.kind}'")
        couplers.append(coupler)
    return TrainSetup(train.name, tuple(vehicles), tuple(efforts), tuple(couplers), path)


def curve_variant(path, config, radius):
    """A track file's alignment with its curve at another radius, m.

    Every arc takes the radius, every clothoid that starts or ends at a
    finite radius (the transitions into and out of the arcs) takes it
    there. Only a track given by its alignment: a turnout's curve comes with
    its crossing and switch profiles.
    """
    if config.turnout is not None:
        raise ConfigError(path, "turnout", "a curve radius variant needs a track given by its alignment (arcs); a "
                                           "turnout's radius comes with its crossing ratio and switch profiles")
    if not _number(radius) or not radius > 0:
        raise ConfigError(path, "alignment", f"a curve radius must be a positive number of metres, got {radius!r}")
    if not any(seg.type == "arc" for seg in config.alignment):
        raise ConfigError(path, "alignment", "a curve radius variant needs an arc in the alignment")
    segments = []
    for seg in config.alignment:
        update = {}
        if seg.type == "arc":
            update["radius"] = float(radius)
        elif seg.type == "clothoid":
            for key in ("radius_start", "radius_end"):
                value = getattr(seg, key)
                if value is not None and np.isfinite(value):
                    update[key] = float(radius)
        segments.append(seg.model_copy(update=update))
    return config.model_copy(update={"alignment": segments})


def turnout_variant(path, config, crossing_ratio, radius):
    """A track file's turnout with another geometry: a 1:``crossing_ratio`` crossing on ``radius`` (m).

    The switch profiles are the synthetic worn switch generated for that
    radius (:func:`railmodel.profiles.switch.generated_switch`: the shipped
    switch's construction and wear).
    """
    from railmodel.profiles.switch import generated_switch

    if config.turnout is None:
        raise ConfigError(path, "alignment", "a turnout geometry variant needs a track with a turnout")
    for name, value in (("crossing ratio", crossing_ratio), ("turnout radius", radius)):
        if not _number(value) or not value > 0:
            raise ConfigError(path, "turnout", f"a {name} must be a positive number, got {value!r}")
    try:
        switch = generated_switch(radius, config.gauge)
    except (ValueError, RailmodelError) as err:
        raise ConfigError(path, "turnout", f"no switch can be built for 1:{crossing_ratio:g} on R {radius:g} m: "
                                           f"{err}") from None
    turnout = config.turnout.model_copy(update={"crossing_ratio": float(crossing_ratio), "radius": float(radius),
                                                "switch_profiles": str(switch)})
    return config.model_copy(update={"turnout": turnout})


def load_track(path, radius=None, crossing_ratio=None):
    """Load a track file and build its alignment (segments or turnout).

    ``radius`` (m): the file's curve at that radius (:func:`curve_variant`);
    with ``crossing_ratio``, its turnout with that geometry
    (:func:`turnout_variant`).
    """
    config = load_model(path, schema.Track)
    if crossing_ratio is not None:
        config = turnout_variant(path, config, crossing_ratio, radius)
    elif radius is not None:
        config = curve_variant(path, config, radius)
    turnout = config.turnout
    try:
        if turnout is not None:
            turnout = turnout_1_in_9(
                turnout.approach_length, turnout.exit_length, radius=turnout.radius,
                ratio=turnout.crossing_ratio, direction=turnout.direction, gauge=config.gauge,
            )
            alignment = turnout.alignment
        else:
            segments = [seg.model_dump(exclude_none=True) for seg in config.alignment]
            alignment = Alignment.from_segments(segments, gauge=config.gauge)
    except TrackError as err:
        where = "turnout" if config.turnout is not None else "alignment"
        where += "" if err.segment is None else f"[{err.segment}]"
        where += f".{err.key}" if err.key else ""
        raise ConfigError(path, where, err.expected) from None
    return TrackSetup(config, alignment, turnout, Path(path))


def load_scenario(path, wagons=None, locomotive=None, radius=None, crossing_ratio=None, **overrides):
    """Load a scenario with its train and track.

    ``overrides`` replace scenario keys (``speed``, ``braking_coefficient``,
    ``coupler``, ...) before validation, so command-line values are checked
    exactly like file values. ``wagons``, ``locomotive`` (``front`` or
    ``rear``), ``radius`` (m) and ``crossing_ratio`` make a variant of the
    scenario's train (:func:`train_variant`) and track (:func:`curve_variant`,
    :func:`turnout_variant`), the axes of a generalised sweep. With
    ``locomotive``, the scenario's effort coefficient (the larger of braking
    and traction) is the locomotive's: braking when it leads, traction when
    it pushes.
    """
    path = Path(path)
    scenario = load_model(path, schema.Scenario, overrides)
    if locomotive in LOCOMOTIVE_POSITIONS:  # the effort coefficient goes with the locomotive
        coefficient = max(scenario.braking_coefficient, scenario.traction_coefficient)
        scenario = scenario.model_copy(update={"braking_coefficient": coefficient if locomotive == "front" else 0.0,
                                               "traction_coefficient": coefficient if locomotive == "rear" else 0.0})
    train = load_train(_existing(path, "train", scenario.train), scenario.coupler, wagons, locomotive)
    for effort in ("braking", "traction"):
        key = f"{effort}_coefficient"
        value = getattr(scenario, key)
        if value > scenario.wheel_rail_friction:
            raise ConfigError(path, key, f"{value} exceeds the adhesion limit wheel_rail_friction = "
                                         f"{scenario.wheel_rail_friction}: the wheels would slide")
        if value > 0 and effort not in train.efforts:
            raise ConfigError(path, key, f"is > 0 but no vehicle of {train.file.name} has effort: {effort}")
    braked = sum(e == "braking" for e in train.efforts)
    if braked > 1 and scenario.simulation.effort_start.signal_speed is None:
        raise ConfigError(path, "simulation.effort_start.signal_speed",
                          f"needed: {braked} vehicles of {train.file.name} brake; the speed of the brake signal "
                          f"along the train, m/s (UIC 540: at least 250 m/s for the air brake)")
    _check_detailed_vehicles(path, scenario.simulation, train)
    track = load_track(_existing(path, "track", scenario.track), radius, crossing_ratio)
    _check_curve_radius(path, train, track)
    model = scenario.simulation.track_model
    if model in schema.SUPPORT_KEYS and track.config.support_for(model) is None:
        raise ConfigError(path, "simulation.track_model", f"'{model}' needs a '{schema.SUPPORT_KEYS[model]}' block "
                                                          f"in the track file {track.file} (the co-running track section)")
    approach = scenario.simulation.approach_normal_contact
    if approach is not None and track.turnout is None:
        raise ConfigError(path, "simulation.approach_normal_contact",
                          f"{approach!r} needs a turnout track (the plain rails before its switch); {track.file} has "
                          f"no turnout")
    if approach is not None and scenario.simulation.normal_contact != "kik_piotrowski":
        raise ConfigError(path, "simulation.approach_normal_contact",
                          f"{approach!r} is for the plain rails before a switch whose normal_contact is "
                          f"'kik_piotrowski'; normal_contact is {scenario.simulation.normal_contact!r}")
    return ScenarioSetup(scenario, train, track, path)
