"""AGCL's language front end: `.agcl` text → checked `Model`, and the objective's LTLf → DFA compiler.

Pipeline (one way only):
    .agcl text ─parse→ lark tree ─tree_to_ast→ AST (spans) ─checks, lower→ Model  (or Diagnostics)
    Model.objective ─ltlf→ minimal DFA over symbolic guards ─paths→ trace paths

This package never imports `solver` or `runtime`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("agcl")  # the installed distribution's, so `agclc --version` cannot drift from it
except PackageNotFoundError:  # a source tree that was never installed
    __version__ = "0+unknown"
