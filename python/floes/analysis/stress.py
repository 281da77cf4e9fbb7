"""Stress-tensor helpers for the per-grain Love-Weber stresses (docs/model.md §6).

Per-grain tensors σ_i [Pa] are 2 x 2 (in-plane), compression positive, as given by the simulation
(σ_i = -(1/(π r_i² h_i)) Σ_j sym(ℓ_i n ⊗ F_ij)).

Examples:
    >>> import numpy as np
    >>> from floes.analysis import principal_stresses, volume_averaged_stress
    >>> s = principal_stresses(np.array([[3.0, 4.0], [4.0, -3.0]]))
    >>> float(s.mean), float(s.max_shear)
    (0.0, 5.0)
    >>> volume_averaged_stress(np.stack([np.eye(2), 3 * np.eye(2)]), [1.0, 1.0], 0.5).tolist()
    [[2.0, 0.0], [0.0, 2.0]]
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..errors import ParameterError

__all__ = ["PrincipalStresses", "principal_stresses", "volume_averaged_stress"]


def _fail(name: str, value: Any, allowed: str) -> None:
    text = repr(value)
    if len(text) > 120:
        text = text[:117] + "..."
    raise ParameterError(f"{name} = {text} is invalid: {allowed}")


def _tensors(sigma: Any) -> np.ndarray:
    try:
        s = np.asarray(sigma, dtype=float)
    except (TypeError, ValueError):
        _fail("sigma", sigma, "must be an array of 2 x 2 stress tensors [Pa]")
    if s.ndim < 2 or s.shape[-2:] != (2, 2):
        _fail("sigma", s.shape, "must have shape (..., 2, 2) [Pa]")
    if not np.all(np.isfinite(s)):
        _fail("sigma", "non-finite entries", "must be finite [Pa]")
    return s


class PrincipalStresses(NamedTuple):
    """Invariants of 2-D stress tensors (unpacks as ``mean, max_shear``).

    Attributes:
        mean (ndarray or float): mean normal stress (σxx + σyy)/2 [Pa] (compression positive).
        max_shear (ndarray or float): maximum shear stress √(((σxx - σyy)/2)² + σxy²) [Pa], >= 0.
    """

    mean: np.ndarray
    max_shear: np.ndarray

    @property
    def sigma1(self) -> np.ndarray:
        """Largest principal stress, mean + max_shear [Pa]."""
        return self.mean + self.max_shear

    @property
    def sigma2(self) -> np.ndarray:
        """Smallest principal stress, mean - max_shear [Pa]."""
        return self.mean - self.max_shear


def principal_stresses(sigma: Any) -> PrincipalStresses:
    """Mean normal stress and maximum shear stress of 2-D stress tensors (Figs. 10-11).

    The off-diagonal term is the symmetric part (σxy + σyx)/2.

    Args:
        sigma (array (..., 2, 2)): stress tensors [Pa], e.g. (N, 2, 2) per grain.

    Returns:
        PrincipalStresses: ``(mean, max_shear)`` [Pa], each of shape ``sigma.shape[:-2]`` (0-d
        arrays for one tensor); ``sigma1``/``sigma2`` give the principal values.

    Raises:
        ParameterError: shape not (..., 2, 2) or non-finite entries.
    """
    s = _tensors(sigma)
    sxx, syy = s[..., 0, 0], s[..., 1, 1]
    sxy = 0.5 * (s[..., 0, 1] + s[..., 1, 0])
    return PrincipalStresses(mean=0.5 * (sxx + syy), max_shear=np.hypot(0.5 * (sxx - syy), sxy))


def volume_averaged_stress(sigma: Any, radius: Any, thickness: Any) -> np.ndarray:
    """Volume-weighted mean of per-grain stress tensors.

    σ̄ = Σ_i V_i σ_i / Σ_i V_i with V_i = π r_i² h_i; for Love-Weber tensors this is the total
    virial over the total volume.

    Args:
        sigma (array (N, 2, 2)): per-grain stress tensors [Pa].
        radius (array (N,) or float): grain radii [m], > 0.
        thickness (array (N,) or float): grain thicknesses [m], > 0.

    Returns:
        ndarray (2, 2): volume-averaged stress [Pa].

    Raises:
        ParameterError: mismatched lengths, no grains, non-positive radius or thickness.
    """
    s = _tensors(sigma)
    if s.ndim != 3:
        _fail("sigma", s.shape, "must have shape (N, 2, 2) [Pa]")
    n = s.shape[0]
    if n == 0:
        _fail("sigma", s.shape, "needs at least one grain")
    out = []
    for name, value in (("radius", radius), ("thickness", thickness)):
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            _fail(name, value, "must be a number or an array of numbers [m]")
        if a.ndim == 0:
            a = np.full(n, float(a))
        if a.shape != (n,):
            _fail(name, a.shape, f"must be a scalar or have shape ({n},) like sigma")
        if not np.all(np.isfinite(a)) or np.any(a <= 0):
            _fail(name, float(np.min(a)), "must be finite and > 0 [m]")
        out.append(a)
    r, h = out
    w = np.pi * r**2 * h
    return np.einsum("i,ijk->jk", w, s) / w.sum()
