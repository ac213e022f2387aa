"""hipwear's version, in one place (the package, the FMU and the sweep files read it)."""
__version__ = "0.1.0"
