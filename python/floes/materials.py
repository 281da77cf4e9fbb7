"""Grain and wall materials (docs/model.md §1)."""

from __future__ import annotations

from dataclasses import dataclass

from . import _validate as v


@dataclass(frozen=True)
class Material:
    """A grain or wall material.

    Args:
        density (float): ice density rho ${density}. Default 910.
        young (float): Young modulus E ${young}. Default 6e9 (Table 1).
        poisson (float): Poisson ratio nu ${poisson}. Default 0.33.
        friction (float): Coulomb friction coefficient mu (Eq. 10) ${friction}. Default 0.7.
        restitution (float): restitution coefficient e ${restitution}. Default 0.5.

    Examples:
        >>> ice = Material(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)
        >>> ice.young
        6000000000.0
    """

    density: float = 910.0
    young: float = 6e9
    poisson: float = 0.33
    friction: float = 0.7
    restitution: float = 0.5

    def __post_init__(self):  # the ranges: the core's table, group "material"
        v.check_fields(self, "material")


Material.__doc__ = v.fill_doc(Material.__doc__, "material")  # units and ranges: the core's table
