"""The project's error types: one per kind of bad input, each naming its source."""


class RailmodelError(Exception):
    """Base of every error railmodel reports to a user (printed without traceback)."""


class ConfigError(RailmodelError):
    """A YAML file is malformed: names the file, the key path and what was expected."""

    def __init__(self, file, key, expected):
        self.file, self.key, self.expected = str(file), key, expected
        where = f"{self.file}: {key}" if key else self.file
        super().__init__(f"{where}: {expected}")


class ProfileError(RailmodelError):
    """A wheel or rail profile file is malformed: names the file and the point."""


class TrackError(RailmodelError, ValueError):
    """A track alignment is malformed: names the segment index and the key.

    ``segment`` is the 0-based index of the offending segment (None for an
    error of the whole alignment), ``key`` the segment key or constructor
    argument, ``expected`` what was expected; the YAML loader can map the
    first two onto its key path.
    """

    def __init__(self, segment, key, expected):
        self.segment, self.key, self.expected = segment, key, expected
        where = "track" if segment is None else f"track segment {segment}"
        if key:
            where += f": {key!r}"
        super().__init__(f"{where}: {expected}")


class SimulationError(RailmodelError):
    """A run cannot be set up (bad combination of scenario, train and track)."""


class SweepError(RailmodelError):
    """A bad sweep specification (grid, couplers, directory): names the option and what was expected."""
