"""Surface waves (Sect. 6.3, docs/model.md §5): regular components and JONSWAP spectra.

    xi(x, t) = S(t / ramp) sum_n a_n cos(k_n . x - omega_n t + phi_n)          (Eq. 31)

Deep water omega^2 = g k, or finite depth H: omega^2 = g k tanh(kH) (solved once per component
by Newton in the core). Angles are radians; the direction is the propagation direction,
counter-clockwise from +x (docs/model.md §9.9). See docs/forcing.md.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from . import _validate as v
from .errors import ParameterError

__all__ = ["Waves"]

# the ranges, units and choices of the parameters are the core's table (groups "waves" and
# "jonswap", floes._core.parameter_ranges()); the spectrum's spreading forms and spacings are
# Python's own (the core sees components only)
AVERAGES = tuple(v.parameter_info("waves", "average")["choices"])  # first: the default
SPREADING_FORMS = ("half-angle", "cosine")


def _components(name: str, value: Any, n: int | None) -> np.ndarray:
    """One value per component, each in the table's range of waves.name."""
    a = np.atleast_1d(value) if np.ndim(value) == 0 else value  # v.array refuses strings
    unit = v.parameter_info("waves", name)["unit"]
    a = v.array(name, a, (None,) if n is None else (n,), unit, finite=False).astype(np.float64)
    return v.param_array("waves", name, a)


class Waves:
    """A sum of linear wave components.

    Args:
        amplitude (float | array (n,)): amplitudes a_n ${amplitude}.
        period (float | array (n,)): periods T_n ${period} (omega_n = 2 pi / T_n).
        direction (float | array (n,)): propagation directions, counter-clockwise from +x
            ${direction}.
        phase (float | array (n,)): phases phi_n ${phase}.
        depth (float | None): water depth H ${depth}; None: deep water.
        average (str): how a grain averages the surface: ``"diameter"`` (default, DESIgn's code:
            slopes by central differences across the diameter, orbital current and heave
            × sin(kr)/(kr)) or ``"disk"`` (the exact disk average: all × 2 J1(kr)/(kr)).
        ramp (float): ramp-in time t_ramp ${ramp}: amplitudes × S(t/t_ramp), S(s) = 3s² − 2s³
            (s < 1), 1 after; 0 (default): on at t = 0.
        gravity (float): g ${gravity}.

    Examples:
        >>> w = Waves(amplitude=[1.5], period=[25.0], direction=[0.0], phase=[0.0])
        >>> round(float(w.wavelength[0]), 1)   # deep water: 2 pi g / omega^2
        975.8
    """

    def __init__(
        self,
        amplitude,
        period,
        direction=0.0,
        phase=0.0,
        *,
        depth: float | None = None,
        average: str = AVERAGES[0],
        ramp: float = 0.0,
        gravity: float = 9.81,
    ):
        amp = _components("amplitude", amplitude, None)
        n = amp.size
        if n == 0:
            raise ParameterError("amplitude: at least one wave component is needed")
        per = _components(
            "period", np.broadcast_to(period, (n,)) if np.ndim(period) == 0 else period, n
        )
        with np.errstate(over="ignore"):
            omega = 2.0 * np.pi / per
        v.param_array("wave_spec", "omega", omega)  # a period too short for ω_n to be a double
        self._init(amp, omega, direction, phase, depth, average, ramp, gravity, None)

    def _init(self, amp, omega, direction, phase, depth, average, ramp, gravity, lattice):
        n = amp.size
        self.amplitude = amp
        self.omega = np.asarray(omega, dtype=np.float64)
        self.direction = _components(
            "direction",
            np.broadcast_to(direction, (n,)) if np.ndim(direction) == 0 else direction,
            n,
        )
        self.phase = _components(
            "phase", np.broadcast_to(phase, (n,)) if np.ndim(phase) == 0 else phase, n
        )
        self.depth = None if depth is None else v.param("waves", "depth", depth)
        self.average = v.param("waves", "average", average)
        self.ramp = v.param("waves", "ramp", ramp)
        self.gravity = v.param("waves", "gravity", gravity)
        self._lattice = lattice  # (nf, nd, k0, dk) for spectra on a uniform wavenumber grid
        for a in (self.amplitude, self.omega, self.direction, self.phase):
            a.setflags(write=False)

    # ------------------------------------------------------------------ spectra
    @classmethod
    def jonswap(
        cls,
        hs: float,
        tp: float,
        direction: float = 0.0,
        *,
        gamma: float = 3.3,
        spreading: float | None = 10.0,
        spreading_form: str = "half-angle",
        n_frequencies: int = 20,
        n_directions: int = 5,
        seed: int = 1,
        frequency_range: tuple = (0.7, 2.5),
        spacing: str = "wavenumber",
        depth: float | None = None,
        average: str = AVERAGES[0],
        ramp: float = 0.0,
        gravity: float = 9.81,
    ) -> Waves:
        """A JONSWAP spectrum with directional spreading, discretised into components.

        S(ω) = α g² ω⁻⁵ exp(−(5/4)(ω_p/ω)⁴) γ^exp(−(ω−ω_p)²/(2σ²ω_p²)), σ = 0.07 (ω ≤ ω_p) or
        0.09; α is fixed by scaling the discrete variance Σ a_n²/2 to (hs/4)² exactly.

        Args:
            hs (float): significant wave height H_s = 4 √m0 ${hs}.
            tp (float): peak period T_p ${tp}.
            direction (float): mean propagation direction θ0 [rad].
            gamma (float): peak enhancement γ ${gamma}.
            spreading (float | None): spreading exponent s ${spreading}; None: unidirectional
                (n_directions is then 1).
            spreading_form (str): ``"half-angle"`` (default, Longuet-Higgins): D(θ) ∝
                cos^(2s)((θ−θ0)/2) on the full circle; ``"cosine"``: D(θ) ∝ cos^(2s)(θ−θ0) on
                ``|θ−θ0| < π/2``.
            n_frequencies (int): number of frequencies (wavenumbers) ${n_frequencies}.
            n_directions (int): number of directions ${n_directions}, spread uniformly over the
                central interval holding 99 % of D; weights D(θ_d) normalised to sum 1.
            seed (int): seed of ``numpy.random.default_rng`` for the phases (uniform in [0, 2π))
                ${seed}.
            frequency_range (tuple): (lo, hi) in units of ω_p, 0 < lo < hi.
            spacing (str): ``"wavenumber"`` (default): uniform in k, which lets the core evaluate
                all components by angle-addition recurrences (fast); ``"frequency"``: uniform in ω
                (general, slower path).
            depth, average, ramp, gravity: as for :class:`Waves`.

        Returns:
            Waves: n_frequencies × n_directions components, ordered frequency-major.

        Examples:
            >>> w = Waves.jonswap(hs=2.0, tp=12.0, n_frequencies=10, n_directions=10, seed=1)
            >>> w.n_components, round(4 * float(np.sqrt(np.sum(w.amplitude ** 2) / 2)), 12)
            (100, 2.0)
        """
        hs = v.param("jonswap", "hs", hs)
        tp = v.param("jonswap", "tp", tp)
        th0 = v.param("waves", "direction", direction)
        gamma = v.param("jonswap", "gamma", gamma)
        n_frequencies = v.param("jonswap", "n_frequencies", n_frequencies)
        n_directions = v.param("jonswap", "n_directions", n_directions)
        seed = v.param("jonswap", "seed", seed)
        form = v.choice("spreading_form", spreading_form, SPREADING_FORMS)
        spacing = v.choice("spacing", spacing, ("wavenumber", "frequency"))
        if spreading is None:
            n_directions = 1
        else:
            spreading = v.param("jonswap", "spreading", spreading)
        try:
            lo, hi = (float(q) for q in frequency_range)
        except (TypeError, ValueError):
            raise ParameterError(
                f"frequency_range = {frequency_range!r} is not allowed; give (lo, hi) in units of omega_p"
            ) from None
        if not (0 < lo < hi and math.isfinite(hi)):
            raise ParameterError(
                f"frequency_range = {frequency_range!r} is not allowed; it must satisfy 0 < lo < hi"
            )
        depth_v = None if depth is None else v.param("waves", "depth", depth)
        g = v.param("waves", "gravity", gravity)
        H = math.inf if depth_v is None else depth_v
        wp = 2 * np.pi / tp
        nf, nd = int(n_frequencies), int(n_directions)

        def omega_of_k(k):
            return np.sqrt(g * k * (np.tanh(k * H) if math.isfinite(H) else 1.0))

        if spacing == "wavenumber":
            klo, khi = _core.wave_number(lo * wp, H, g), _core.wave_number(hi * wp, H, g)
            dk = (khi - klo) / nf
            # cells of width dk centred on k_f = (m + f) dk with an integer m >= 1: the core then
            # gets exp(i k_0 s) from exp(i dk s) by powering (the range shifts by < dk/2)
            m = max(1, round(klo / dk + 0.5))
            k = (m + np.arange(nf)) * dk
            w = omega_of_k(k)
            # dω/dk: the group velocity g/(2ω) (tanh kH + kH sech² kH)
            if math.isfinite(H):
                kh = np.minimum(k * H, 350.0)  # sech² is 0 to double precision beyond
                cg = g / (2 * w) * (np.tanh(kh) + kh / np.cosh(kh) ** 2)
            else:
                cg = g / (2 * w)
            dw = cg * dk
            lattice_k = (float(m * dk), float(dk))
        else:
            dwu = (hi - lo) * wp / nf
            w = lo * wp + (np.arange(nf) + 0.5) * dwu
            dw = np.full(nf, dwu)
            lattice_k = None
        sigma = np.where(w <= wp, 0.07, 0.09)
        S = (
            g**2
            * w**-5.0
            * np.exp(-1.25 * (wp / w) ** 4)
            * gamma ** np.exp(-((w - wp) ** 2) / (2 * sigma**2 * wp**2))
        )
        if nd == 1:
            th = np.array([th0])
            D = np.ones(1)
        else:
            th, D = _directions(th0, spreading, form, nd)
        E = (S * dw)[:, None] * D[None, :]
        E *= (hs / 4.0) ** 2 / E.sum()
        amp = np.sqrt(2.0 * E).ravel()
        rng = np.random.default_rng(int(seed))
        phase = rng.uniform(0.0, 2.0 * np.pi, size=(nf, nd)).ravel()
        obj = cls.__new__(cls)
        lattice = None if lattice_k is None else (nf, nd, lattice_k[0], lattice_k[1])
        obj._init(amp, np.repeat(w, nd), np.tile(th, nf), phase, depth_v, average, ramp, g, lattice)
        obj.spectrum = {
            "hs": hs,
            "tp": tp,
            "direction": th0,
            "gamma": gamma,
            "spreading": spreading,
            "spreading_form": form,
            "n_frequencies": nf,
            "n_directions": nd,
            "seed": int(seed),
            "frequency_range": (lo, hi),
            "spacing": spacing,
        }
        return obj

    # ------------------------------------------------------------------ derived
    @property
    def n_components(self) -> int:
        return int(self.amplitude.size)

    @property
    def period(self) -> np.ndarray:
        """Periods T_n = 2π/ω_n [s]."""
        return 2.0 * np.pi / self.omega

    @property
    def wavenumber(self) -> np.ndarray:
        """Wavenumbers ``|k_n|`` [rad/m] from the dispersion relation."""
        H = math.inf if self.depth is None else self.depth
        return np.array([_core.wave_number(float(w), H, self.gravity) for w in self.omega])

    @property
    def wavelength(self) -> np.ndarray:
        """Wavelengths ``2π/|k_n|`` [m]."""
        return 2.0 * np.pi / self.wavenumber

    def ramp_factor(self, t) -> np.ndarray:
        """S(t/t_ramp) [-]."""
        t = np.asarray(t, dtype=np.float64)
        if self.ramp == 0:
            return np.ones_like(t)
        s = np.clip(t / self.ramp, 0.0, 1.0)
        return s * s * (3.0 - 2.0 * s)

    def elevation(self, x, y, t) -> np.ndarray:
        """Surface elevation ξ(x, y, t) at points (no grain averaging), ramp included [m]."""
        x, y, t = np.broadcast_arrays(*(np.asarray(q, dtype=np.float64) for q in (x, y, t)))
        k = self.wavenumber
        kx, ky = k * np.cos(self.direction), k * np.sin(self.direction)
        psi = (
            np.multiply.outer(x, kx)
            + np.multiply.outer(y, ky)
            - np.multiply.outer(t, self.omega)
            + self.phase
        )
        return self.ramp_factor(t) * (np.cos(psi) @ self.amplitude)

    def __repr__(self):
        kind = "JONSWAP" if getattr(self, "spectrum", None) else "regular"
        return (
            f"<floes.Waves ({kind}): {self.n_components} component(s), "
            f"{'deep water' if self.depth is None else f'depth {self.depth:g} m'}, "
            f"average={self.average!r}, ramp={self.ramp:g} s>"
        )

    def _args(self) -> tuple:
        nf, nd, k0, dk = self._lattice if self._lattice is not None else (0, 0, 0.0, 0.0)
        return (
            self.amplitude,
            self.omega,
            self.direction,
            self.phase,
            math.inf if self.depth is None else self.depth,
            self.gravity,
            self.average,
            self.ramp,
            nf,
            nd,
            k0,
            dk,
        )


Waves.__doc__ = v.fill_doc(Waves.__doc__, "waves")
Waves.jonswap.__func__.__doc__ = v.fill_doc(Waves.jonswap.__doc__, "jonswap")


def _directions(th0: float, s: float, form: str, nd: int) -> tuple:
    """nd midpoint directions over the central interval holding 99 % of D, with weights."""
    half = np.pi if form == "half-angle" else np.pi / 2
    u = np.linspace(-half, half, 20001)
    d = _spread(u, s, form)
    c = np.cumsum(d)
    c /= c[-1]
    # the symmetric interval [-W, W] that holds 99 % of the mass
    W = float(u[np.searchsorted(c, 0.995)])
    W = min(max(W, 1e-6), half)
    du = 2 * W / nd
    off = -W + (np.arange(nd) + 0.5) * du
    D = _spread(off, s, form)
    return th0 + off, D / D.sum()


def _spread(u, s, form):
    if form == "half-angle":
        return np.cos(u / 2) ** (2 * s)
    return np.where(np.abs(u) < np.pi / 2, np.abs(np.cos(u)) ** (2 * s), 0.0)
