"""LTLf: span-free formulas, the direct finite-trace semantics, and the LTLf → minimal DFA compiler."""
