"""msflow: a fluid-coupled distinct element method for YADE.

Every ball carries a measurement sphere (the paper's radius 2R for equal balls; ``sphereRadius`` and
``sphereFactor`` size it for graded ones, doc/method.md); the strain of each sphere is fitted by least squares to the motion of the balls and walls that cut it, the volumetric
strain changes the sphere's pore pressure, Darcy's law exchanges fluid between neighbouring spheres and the
pressures push on balls and walls.

:class:`FluidCore` is the YADE-independent core on numpy arrays.
"""
from .core import FluidCore

try:  # the engine needs YADE; the core does not
    from .engine import MeasurementSphereFlowEngine
except ImportError:
    MeasurementSphereFlowEngine = None

__version__ = "0.1.0"
__all__ = ["FluidCore", "MeasurementSphereFlowEngine", "__version__"]
