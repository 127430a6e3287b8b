"""The check passes, in the order they run.

`PASSES` read the AST (through a `Context`) and yield diagnostics; when none of them reported an error the AST
is lowered to a `Model` and `MODEL_PASSES` run on it (they may use `Model.spans` for positions). Append a pass
to either tuple to add a check; `frontend.check_source` runs both.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from agcl_dsl.checks.context import Context
from agcl_dsl.checks.effects import check_effects
from agcl_dsl.checks.environment import check_environment, check_hindsight, check_rewards
from agcl_dsl.checks.names import check_names
from agcl_dsl.checks.objective import check_objective_language
from agcl_dsl.checks.propositions import check_propositions
from agcl_dsl.checks.sections import check_sections
from agcl_dsl.checks.settings import check_settings
from agcl_dsl.checks.types import check_types
from agcl_dsl.diagnostics import Diagnostic
from agcl_dsl.model import Model

Pass = Callable[[Context], Iterable[Diagnostic]]
ModelPass = Callable[[Model], Iterable[Diagnostic]]

PASSES: tuple[Pass, ...] = (
    check_sections,
    check_names,
    check_types,
    check_propositions,
    check_settings,
    check_environment,
    check_rewards,
    check_hindsight,
)

MODEL_PASSES: tuple[ModelPass, ...] = (check_effects, check_objective_language)
