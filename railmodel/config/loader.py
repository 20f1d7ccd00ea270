"""Loading YAML data files into validated, frozen models, with paths resolved.

Every problem is reported as one :class:`railmodel.errors.ConfigError` that
names the file, the key path (``carbody.mass``, ``vehicles[1].effort``) and
what was expected. Only ``yaml.safe_load`` is used.
"""

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import yaml
from pydantic import TypeAdapter, ValidationError

import railmodel.config.schema as schema  # the module, not the package (no import cycle)
from railmodel.errors import ConfigError, TrackError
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


def load_vehicle(path):
    return load_model(path, schema.Vehicle)


def load_coupler(path):
    return load_model(path, schema.Coupler)


def load_train(path, coupler_kind=None):
    """Load a train; ``coupler_kind`` (if given) replaces every coupler of the file."""
    path = Path(path)
    train = load_model(path, schema.Train)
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


def load_track(path):
    """Load a track file and build its alignment (segments or turnout)."""
    config = load_model(path, schema.Track)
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


def load_scenario(path, **overrides):
    """Load a scenario with its train and track.

    ``overrides`` replace scenario keys (``speed``, ``braking_coefficient``,
    ``coupler``, ...) before validation, so command-line values are checked
    exactly like file values.
    """
    path = Path(path)
    scenario = load_model(path, schema.Scenario, overrides)
    train = load_train(_existing(path, "train", scenario.train), scenario.coupler)
    for effort in ("braking", "traction"):
        key = f"{effort}_coefficient"
        value = getattr(scenario, key)
        if value > scenario.wheel_rail_friction:
            raise ConfigError(path, key, f"{value} exceeds the adhesion limit wheel_rail_friction = "
                                         f"{scenario.wheel_rail_friction}: the wheels would slide")
        if value > 0 and effort not in train.efforts:
            raise ConfigError(path, key, f"is > 0 but no vehicle of {train.file.name} has effort: {effort}")
    track = load_track(_existing(path, "track", scenario.track))
    if scenario.simulation.track_model == "co_running" and track.config.support is None:
        raise ConfigError(path, "simulation.track_model", f"'co_running' needs a 'support' block in the track "
                                                          f"file {track.file} (the co-running track section)")
    return ScenarioSetup(scenario, train, track, path)
