"""quadsyn: flight logs -> identified models -> synthesized controllers -> closed-loop validation."""

__version__ = "0.1.0"
