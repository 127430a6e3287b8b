"""AGCL's tool: the `agcl` command (`agcl.cli`), and what drives the compiler and the runtime together.

It sits above both: `agcl run` and `agcl render` are the runtime's (`runtime.cli`), `agcl bench` (agcl/bench/)
compiles each task's plans through the solver's API and trains them through the runtime. Neither the solver
nor the runtime imports this package (tests/runtime/test_layering.py).
"""
