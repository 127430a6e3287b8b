"""AGCL's curriculum search: source tasks P(ω), jump scores and solver-backed selection, written as plan.json.

This package imports only `agcl_dsl`'s model and DFA types; `runtime` reads the plan it writes.
"""
