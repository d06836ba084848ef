"""movosc: dynamics of beams crossed by moving oscillators (Muscolino, Palmeri & Sofi 2009).

Sub-packages: ``movosc.symbolic`` (SymPy derivation, generation time only),
``movosc.generated`` (committed CasADi artifacts) and ``movosc.runtime`` (NumPy + CasADi).
"""

__version__ = "0.1.0"
