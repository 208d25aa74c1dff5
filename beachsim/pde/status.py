"""Status codes, the per-evaluation information and the errors of the PDE solver."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

ST_OK = 0
ST_NONCONVEX = 1       # a principal radius of curvature is not positive (or not finite)
ST_NOT_STAR = 2        # the radial function is not positive / the surface is tangent to a ray


class RhsInfo(NamedTuple):
    """What one right-hand-side evaluation learns about the shape.

    Attributes
    ----------
    status : int
        ``ST_OK``, ``ST_NONCONVEX`` or ``ST_NOT_STAR``.
    min_radius : float
        Smallest principal radius of curvature on the grid, mm (the offending
        value when not convex).
    d_max : float
        Largest linearised diffusivity of the flow, mm^2 per unit time (sets
        the implicit stabiliser).
    t_scale : float
        Smallest ``R_min / v`` over the grid, time units (sets the step).
    where : numpy.ndarray
        Unit vector of the grid point of ``min_radius`` (or of the failure).
    """

    status: int
    min_radius: float
    d_max: float
    t_scale: float
    where: np.ndarray


class PDEError(RuntimeError):
    """The PDE solution broke down (the message says why and what to change)."""


class ConvexityLostError(PDEError):
    """A principal radius of curvature became non-positive during the run."""


class StarShapeLostError(PDEError):
    """The radial function stopped describing a star-shaped surface about the centroid."""
