"""SO(3): exp and log of rotation vectors ψ (rad), from gic::lie::so3."""

from ._gic import so3 as _so3

exp = _so3.exp
log = _so3.log

__all__ = ["exp", "log"]
