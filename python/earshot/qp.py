# SPDX-License-Identifier: MIT
"""The product's exact 2-variable QP (docs/qp.md): ``solve(target, weight, lower, upper, normals, offsets)``."""
from ._earshot.qp import MAX_ROWS, Result, solve

__all__ = ["solve", "Result", "MAX_ROWS"]
