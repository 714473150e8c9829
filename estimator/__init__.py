"""Dizzy's estimator: MatrixPilot DCM variants, simulator, theory, metrics and importers.

Pure computation: imports numpy, numba, pandas-free stdlib code and pydantic's schema
helpers only; never the server.
"""

__version__ = "0.1.0"
