"""The plan contract: plan.json as `agclc compile` writes it and `agcl run` reads it, in one place.

The layer below both the solver and the runtime (the runtime never imports the solver). Modules:
- `models`: the frozen dataclasses, with every field's type and bounds (PLAN_VERSION);
- `io`: canonical JSON out (`plan_text`, `dump_plan`), strict reading in (`load_plan`, `plan_from_json`);
- `integrity`: the semantic checks no type states (`check_integrity`) and `PlanError`;
- `schema`: the JSON Schema generated from the models (`python -m agcl_dsl.plan.schema`).
Serialisation, validation and the schema all follow from the models' type hints through one walker,
`agcl_dsl.typedjson`. Import the names from here.
"""

from agcl_dsl.plan.integrity import PlanError, check_integrity
from agcl_dsl.plan.io import dump_plan, load_plan, plan_from_json, plan_text, plan_to_json
from agcl_dsl.plan.models import (
    PLAN_VERSION,
    Assignment,
    Plan,
    PlanAuto,
    PlanClass,
    PlanCurriculum,
    PlanEdge,
    PlanEnvironment,
    PlanProposition,
    PlanRepair,
    PlanStrategy,
    PlanThreshold,
    PlanTraining,
    SolverInfo,
    Vertex,
    plan_classes,
)

__all__ = [
    "PLAN_VERSION",
    "Assignment",
    "Plan",
    "PlanAuto",
    "PlanClass",
    "PlanCurriculum",
    "PlanEdge",
    "PlanEnvironment",
    "PlanError",
    "PlanProposition",
    "PlanRepair",
    "PlanStrategy",
    "PlanThreshold",
    "PlanTraining",
    "SolverInfo",
    "Vertex",
    "check_integrity",
    "dump_plan",
    "load_plan",
    "plan_from_json",
    "plan_classes",
    "plan_text",
    "plan_to_json",
]
