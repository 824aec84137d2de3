"""quadsyn: flight logs -> identified models -> synthesized controllers -> validation."""

__version__ = "0.1.0"
