import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["exp", "log"]

def exp(psi: ArrayLike) -> NDArray[np.float64]:
    """R = exp(ψ̂), 3×3; ψ a rotation vector (rad), shape (3,)."""

def log(r: ArrayLike) -> NDArray[np.float64]:
    """ψ = log(R) (rad, ‖ψ‖ ≤ π), shape (3,); R checked, 3×3."""
