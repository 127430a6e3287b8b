"""Errors for environments a plan cannot be run on: an unknown id, a bad setting, an impossible world."""

from __future__ import annotations


class EnvironmentConfigError(ValueError):
    """A plan's environment part cannot be built; the message says what and how to fix it."""


class UnknownEnvironment(EnvironmentConfigError):
    """The plan names an environment id the runtime does not ship."""

    def __init__(self, env_id: str, known: tuple[str, ...] = ()):
        self.env_id = env_id
        self.known = known
        hint = f" (known: {', '.join(known)})" if known else ""
        super().__init__(f"unknown environment {env_id!r}{hint}")
