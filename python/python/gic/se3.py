"""SE(3): exp and log in exponential coordinates ξ = [b; ψ] (m, rad;
translation first), from gic::lie::se3."""

from ._gic import se3 as _se3

exp = _se3.exp
log = _se3.log

__all__ = ["exp", "log"]
