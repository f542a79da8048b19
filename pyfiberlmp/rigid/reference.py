"""Closed-form reference hydrodynamics used to check and compare the bead-shell model.

The spheroid resistance functions, the Jeffery period and the free-draining
chain's Jeffery ratio are the plugin's own (:mod:`pyfiberlmp.model`).

- Right circular cylinders, ``p = L/d``, ``2 < p < 30``: Tirado, Martinez & Garcia de
  la Torre, J. Chem. Phys. 81, 2047 (1984): ``f_t = 3 pi eta L / (ln p + nu)``,
  ``nu = 0.312 + 0.565/p - 0.100/p^2``; end-over-end rotation
  ``f_r = pi eta L^3 / (3 (ln p + delta))``, ``delta = -0.662 + 0.917/p - 0.050/p^2``.
  Fits to linearly extrapolated bead shells; they lie 1.3-2.8% below the boundary-integral
  solution (:mod:`.axisym`) at p = 2-20 and are kept for comparison only
  (``benchmarks/bench_rigid.py``); the tests use :mod:`.axisym`.
- Jeffery (1922): ``B = (r_e^2 - 1)/(r_e^2 + 1)`` and back.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "cylinder_translational_friction",
    "cylinder_rotational_friction",
    "jeffery_b",
    "aspect_ratio_from_b",
]


def cylinder_translational_friction(length: float, diameter: float, eta: float = 1.0) -> float:
    """Orientation-averaged translational friction of a cylinder (TGT 1984)."""
    p = length / diameter
    nu = 0.312 + 0.565 / p - 0.100 / p**2
    return 3.0 * np.pi * eta * length / (np.log(p) + nu)


def cylinder_rotational_friction(length: float, diameter: float, eta: float = 1.0) -> float:
    """End-over-end rotational friction of a cylinder about its centre (TGT 1984)."""
    p = length / diameter
    delta = -0.662 + 0.917 / p - 0.050 / p**2
    return np.pi * eta * length**3 / (3.0 * (np.log(p) + delta))


def jeffery_b(r_e: float) -> float:
    """Bretherton parameter ``B = (r_e^2 - 1)/(r_e^2 + 1)``."""
    return (r_e**2 - 1.0) / (r_e**2 + 1.0)


def aspect_ratio_from_b(b: float) -> float:
    """Equivalent aspect ratio ``r_e = sqrt((1 + B)/(1 - B))``."""
    return float(np.sqrt((1.0 + b) / (1.0 - b)))
