"""Errors for environments a plan cannot be run on: an unknown id, a bad setting, an impossible world.

All are user errors (`agcl_dsl.diagnostics.UserError`, exit 2 in `agcl`) located by the plan's JSON path;
they stay `ValueError`s for callers that catch those. `EnvironmentConfigError` itself is the catalogue's
(`agcl_dsl.environments`), so the compiler's buildability checks raise it without importing the runtime.
"""

from __future__ import annotations

from agcl_dsl.environments import EnvironmentConfigError  # the root, below the compiler and the runtime


class UnknownEnvironment(EnvironmentConfigError):
    """The plan names an environment id the runtime does not ship."""

    default_code = "E211"
    default_path = "$.environment.id"

    def __init__(self, env_id: str, known: tuple[str, ...] = ()):
        self.env_id = env_id
        self.known = known
        hint = f" (known: {', '.join(known)})" if known else ""
        super().__init__(f"unknown environment {env_id!r}{hint}")


class UnknownTask(EnvironmentConfigError):
    """`gym.make(id, plan=..., task=...)` names a task the plan does not have (or a task without a plan)."""

    default_code = "E214"
    default_path = "$.curriculum.vertices"
