"""The exceptions and warnings of the maglev package."""

from __future__ import annotations

from typing import List, Optional, Tuple


class ScenarioError(ValueError):
    """Bad input: a scenario (or an override) the simulator refuses, as ``maglev check`` lists it.

    ``problems`` holds every problem found, each a ``(key, reason)`` pair: ``key`` is the
    scenario key (``"motion.speed"``, ``"vehicle.magnets[3].mass"``) or ``None`` when the
    problem has none (a TOML syntax error, an unreadable file). ``source`` names the scenario.
    A physical failure of a run is not a ScenarioError: the run's status is ``"failed"``.
    """

    problems: List[Tuple[Optional[str], str]]
    source: str

    def __init__(self, message: str, problems: List[Tuple[Optional[str], str]], source: str) -> None:
        super().__init__(message)
        self.problems = [(k, r) for k, r in problems]
        self.source = source

    @property
    def keys(self) -> List[Optional[str]]:
        """The key of every problem, in order."""
        return [k for k, _ in self.problems]


class MaglevWarning(UserWarning):
    """A setting that makes a result suspect (the ``warnings`` of ``summary.json``)."""
