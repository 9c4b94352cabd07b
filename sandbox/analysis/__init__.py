"""What simulated studies and pilots with participants share: the design (condition orders and
trial seeds), the metrics of a recording, the within-subject statistics, the report tables and
the figures. `sandbox.simstudy` and `sandbox.pilot` build on it; it imports neither."""

from scenes.toml_table import TableError


class StudyError(TableError):
    """A study file, folder or argument that cannot be used: `source: key: expected ...`."""


__all__ = ["StudyError"]
