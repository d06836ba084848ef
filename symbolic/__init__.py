"""SymPy derivation of the moving-oscillator equations (generation time only; never imported at run time)."""
