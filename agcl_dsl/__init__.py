"""AGCL's language front end: `.agcl` text → checked `Model`, and the objective's LTLf → DFA compiler.

Pipeline (one way only):
    .agcl text ─parse→ lark tree ─build→ AST (spans) ─checks→ Model  (or Diagnostics)
    Model.objective ─ltlf→ minimal DFA over symbolic guards ─paths→ trace paths

This package never imports `solver` or `runtime`.
"""

__version__ = "0.1.0"
