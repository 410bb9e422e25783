from numpy.typing import ArrayLike, NDArray
import numpy as np

from gic._gic import Pose, _PoseLike

__all__ = ["exp", "log"]

def exp(xi: ArrayLike) -> Pose:
    """g = exp(ξ̂) for ξ = [b; ψ] (m, rad), shape (6,)."""

def log(g: _PoseLike) -> NDArray[np.float64]:
    """ξ = log(g) = [b; ψ] (m, rad), shape (6,); g a Pose or a checked 4×4."""
