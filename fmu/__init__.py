"""The freeflyer plant as an FMU (FMI 2.0 / 3.0 co-simulation): see :mod:`freeflyer.fmu.builder`."""
from .builder import SUPPORTED_VERSIONS, FMUBuildError, build_fmu, cached_fmu

__all__ = ["SUPPORTED_VERSIONS", "FMUBuildError", "build_fmu", "cached_fmu"]
