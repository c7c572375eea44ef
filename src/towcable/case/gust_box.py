"""Synthesis of a frozen isotropic turbulence field on a grid (docs/turbulence.md).

Each component ``c`` (east, north, up) of the field is the same component of an
isotropic field of unit variance whose energy spectrum is the standard's (Dryden or
von Kármán) at that component's scale length.  The three are generated from independent
noise, so the cross-correlations of different components at separated points, which
vanish at zero separation and along the axes, are left out; each component's own
correlation between any two points is the isotropic one.

The grid: ``x`` (east) periodic, swept by the aircraft; ``y`` (north) periodic, or a single
row when the path never turns (the field is then exact on the vertical plane ``y = 0``
through the track); ``z`` (up) planes ``dz`` apart.  Along ``x`` (and ``y``) the spectrum
is sampled at the box's wavenumbers, wavelengths shorter than four samples left out, and
the samples are B-spline coefficients (the cubic B-spline through them is the field).
Across the rest (``z``, and ``y`` on a single row) the field is exact at the grid points:
for each horizontal wavenumber the covariance between planes ``Delta z`` apart is the
spectral tensor integrated in closed form over the wavenumbers not sampled (modified
Bessel functions), embedded in a circulant over a vertical period of the depth plus four
scale lengths, so that the field's values at the planes have exactly the standard's
statistics, whatever the plane spacing.

Where the scale length changes with height (below 2000 ft) each run of planes with one
scale length (a band) is generated with that scale from the same noise, and each plane
keeps its own band's values; :func:`plane_correlations` gives the correlation of
neighbouring planes that the kernel's interpolation between them needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import special

FloatArray = NDArray[np.float64]

#: von Kármán's constant ``a = Gamma(1/3) / (sqrt(pi) Gamma(5/6))`` (1.339).
VON_KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))


@dataclass(frozen=True)
class SpectrumForm:
    """The isotropic energy spectrum of unit variance, ``E(k) = 4 pi c0 l (l k)^4 /
    (1 + (l k)^2)^s2`` [m^3/s^2 per unit variance], written as ``E / (4 pi k^2) = c0 l^3
    (Q^-s1 - Q^-s2)`` with ``Q = 1 + (l k)^2`` and ``s2 = s1 + 1``."""

    c0: float
    ell: float  # [m]
    s1: float

    @property
    def s2(self) -> float:
        """The exponent of ``Q`` in ``E / (4 pi k^4)``."""
        return self.s1 + 1.0


def spectrum_form(model: str, scale: float) -> SpectrumForm:
    """The form of ``model`` ("dryden" or "von_karman") at scale length ``scale`` [m]
    (MIL-F-8785C's ``L``: the longitudinal integral scale)."""
    if model == "dryden":  # E = (8 / pi) L (L k)^4 / (1 + (L k)^2)^3
        s1, ell = 2.0, scale
    else:  # E proportional to (a L k)^4 / (1 + (a L k)^2)^(17/6)
        s1, ell = 11.0 / 6.0, VON_KARMAN_A * scale
    # (2/3) integral E dk = 1: integral x^4 (1 + x^2)^-s2 dx = B(5/2, s2 - 5/2) / 2
    c0 = 3.0 / (4.0 * math.pi * special.beta(2.5, s1 + 1.0 - 2.5))
    return SpectrumForm(c0, ell, s1)


def _h(mu: float, x: FloatArray) -> FloatArray:
    """``x^mu K_mu(x)`` for ``x >= 0`` (its limit ``2^(mu-1) Gamma(mu)`` at 0, mu > 0)."""
    out = np.empty_like(x)
    pos = x > 0.0
    xp = x[pos]
    out[pos] = np.exp(mu * np.log(xp) - xp) * special.kve(mu, xp)
    out[~pos] = 2.0 ** (mu - 1.0) * math.gamma(mu) if mu > 0 else np.inf
    return out


def _x2h(mu: float, x: FloatArray) -> FloatArray:
    """``x^(2 + mu) K_mu(x)`` for ``x >= 0`` (0 at 0, for ``|mu| < 2 + mu``)."""
    out = np.zeros_like(x)
    pos = x > 0.0
    xp = x[pos]
    out[pos] = np.exp((2.0 + mu) * np.log(xp) - xp) * special.kve(mu, xp)
    return out


def line_cross_spectra(form: SpectrumForm, kx: FloatArray, dz: FloatArray) -> FloatArray:
    """Cross-spectra ``(3, len(kx), len(dz))`` [m/rad per unit variance] of the field on
    a vertical plane through the track: for each along-track wavenumber ``kx`` [rad/m]
    (two-sided), the covariance density between two points ``dz`` [m] apart vertically,
    of components east (along ``x``), north (across) and up: the spectral tensor
    integrated over the cross-track and vertical wavenumbers (Hankel transforms in
    closed form)."""
    ell, c0, s1, s2 = form.ell, form.c0, form.s1, form.s2
    gamma = np.sqrt(1.0 + (ell * kx) ** 2)[:, None]
    x = gamma * (np.abs(dz)[None, :] / ell)

    def u(s: float) -> FloatArray:  # integral Q^-s e^(i kz dz) dky dkz
        nu = s - 1.0
        return (2.0 * math.pi / ell**2 * 2.0**-nu / math.gamma(s)) * gamma ** (-2 * nu) \
            * _h(nu, x)

    nu2 = s2 - 1.0
    c2 = 2.0 * math.pi / ell**2 * 2.0**-nu2 / math.gamma(s2) * gamma ** (-2 * nu2) \
        * (gamma / ell) ** 2
    w_across = c2 * _h(nu2 - 1.0, x)  # integral ky^2 Q^-s2 e^(i kz dz)
    w_up = c2 * (_h(nu2 - 1.0, x) - _x2h(nu2 - 2.0, x))  # integral kz^2 Q^-s2 ...
    common = c0 * ell**3 * (u(s1) - u(s2))
    return np.stack([common - (kx**2)[:, None] * c0 * ell**5 * u(s2),
                     common - c0 * ell**5 * w_across, common - c0 * ell**5 * w_up])


def plane_cross_spectra(form: SpectrumForm, kx: FloatArray, ky: FloatArray,
                        dz: FloatArray) -> FloatArray:
    """Cross-spectra ``(3, len(kx), len(ky), len(dz))`` [m^2/rad^2 per unit variance]
    of the field for each horizontal wavenumber ``(kx, ky)`` [rad/m] between points
    ``dz`` [m] apart vertically: the spectral tensor integrated over the vertical
    wavenumber in closed form."""
    ell, c0, s1, s2 = form.ell, form.c0, form.s1, form.s2
    kh2 = kx[:, None] ** 2 + ky[None, :] ** 2
    beta = np.sqrt(1.0 + ell**2 * kh2)[..., None]
    x = beta * (np.abs(dz) / ell)

    def t(s: float) -> FloatArray:  # integral Q^-s e^(i kz dz) dkz
        mu = s - 0.5
        return (2.0 * math.sqrt(math.pi) / (ell * math.gamma(s)) * 2.0**-mu) \
            * beta ** (-2 * mu) * _h(mu, x)

    t2 = t(s2)
    common = c0 * ell**3 * (t(s1) - t2)
    return np.stack([common - (kx**2)[:, None, None] * c0 * ell**5 * t2,
                     common - (ky**2)[None, :, None] * c0 * ell**5 * t2,
                     c0 * ell**5 * kh2[..., None] * t2])


@dataclass(frozen=True)
class Grid:
    """The synthesis grid: ``nx`` x ``ny`` horizontal samples ``dx``, ``dy`` apart
    (``ny = 1``: a vertical plane), ``nz`` planes ``dz`` apart over the vertical period
    [m]."""

    nx: int
    dx: float
    ny: int
    dy: float
    nz: int
    dz: float

    def wavenumbers(self) -> tuple[FloatArray, FloatArray]:
        """``kx`` (rfft layout) and ``ky`` (fft layout, one zero for a plane) [rad/m]."""
        kx = 2.0 * math.pi * np.fft.rfftfreq(self.nx, self.dx)
        ky = 2.0 * math.pi * np.fft.fftfreq(self.ny, self.dy) if self.ny > 1 \
            else np.zeros(1)
        return kx, ky

    def cut(self) -> float:
        """The shortest wavelength kept along the sampled axes: four samples [rad/m]."""
        return 2.0 * math.pi / (4.0 * self.dx)


def mode_variances(form: SpectrumForm, grid: Grid, component: int) -> FloatArray:
    """The variance of each mode ``(nz, ny, nx // 2 + 1)`` of a unit field's component,
    times ``nx ny`` (numpy's FFT scaling; zero beyond the cut), before the B-spline
    pre-filter."""
    kx, ky = grid.wavenumbers()
    kc = grid.cut() * (1.0 + 1e-12)
    keep_x = np.flatnonzero(np.abs(kx) <= kc)
    keep_y = np.flatnonzero(np.abs(ky) <= kc)
    half = grid.nz // 2 + 1
    lags = np.arange(half) * grid.dz
    dkx = 2.0 * math.pi / (grid.nx * grid.dx)
    if grid.ny == 1:
        cov = dkx * line_cross_spectra(form, kx[keep_x], lags)[component][:, None, :]
    else:
        dky = 2.0 * math.pi / (grid.ny * grid.dy)
        # ky enters as ky^2: compute each |ky| once
        ay, inverse = np.unique(np.abs(ky[keep_y]), return_inverse=True)
        cov = dkx * dky * plane_cross_spectra(form, kx[keep_x], ay, lags)[component]
        cov = cov[:, inverse, :]
    # the circulant over the vertical period: lag l and nz - l are the same distance
    full = np.concatenate([cov, cov[..., 1:grid.nz - half + 1][..., ::-1]], axis=-1)
    lam = np.fft.fft(full, axis=-1).real
    np.maximum(lam, 0.0, out=lam)  # round-off of a positive-definite embedding
    out = np.zeros((grid.nz, grid.ny, kx.size))
    block = np.moveaxis(lam, -1, 0) * (grid.nx * grid.ny)  # (nz, kept x, kept y)
    out[np.ix_(np.arange(grid.nz), keep_y, keep_x)] = np.swapaxes(block, 1, 2)
    return out


def spline_prefilter(grid: Grid) -> FloatArray:
    """The cubic B-spline's response at the samples, ``(2 + cos(k d)) / 3`` per sampled
    axis, ``(1, ny, nx // 2 + 1)``: divided out so the spline passes through the field."""
    kx, ky = grid.wavenumbers()
    fx = (2.0 + np.cos(kx * grid.dx)) / 3.0
    fy = (2.0 + np.cos(ky * grid.dy)) / 3.0 if grid.ny > 1 else np.ones(1)
    return (fy[:, None] * fx[None, :])[None, :, :]


def synthesize(noise: NDArray[np.complex64], variances: FloatArray, grid: Grid,
               planes: int) -> NDArray[np.float32]:
    """The B-spline coefficients of a unit field from the transformed white noise
    ``noise`` and the mode variances: the lowest ``planes`` planes, ``(planes, ny, nx)``."""
    from scipy import fft

    gain = (np.sqrt(variances) / spline_prefilter(grid)).astype(np.float32)
    field = fft.irfftn(noise * gain, s=(grid.nz, grid.ny, grid.nx), axes=(0, 1, 2),
                       workers=-1)
    return np.ascontiguousarray(field[:planes], dtype=np.float32)


def white_noise(rng: np.random.Generator, grid: Grid) -> NDArray[np.complex64]:
    """Unit white noise on the grid, transformed (rfft over all axes), single precision."""
    from scipy import fft

    w = rng.standard_normal((grid.nz, grid.ny, grid.nx), dtype=np.float32)
    return fft.rfftn(w, axes=(0, 1, 2), workers=-1)


def plane_correlations(lower: FloatArray, upper: FloatArray, grid: Grid) -> float:
    """The correlation of a unit field's values at two neighbouring planes, the lower
    from mode variances ``lower``, the upper from ``upper`` (the same noise)."""
    m = np.fft.fftfreq(grid.nz) * grid.nz
    phase = np.cos(2.0 * math.pi * m / grid.nz)[:, None, None]
    weight = np.full(lower.shape[-1], 2.0)
    weight[0] = 1.0
    if grid.nx % 2 == 0:
        weight[-1] = 1.0
    cov = float(np.sum(weight * np.sqrt(lower * upper) * phase))
    var = math.sqrt(float(np.sum(weight * lower)) * float(np.sum(weight * upper)))
    return cov / var if var > 0 else 0.0


def retained_variance(variances: FloatArray, grid: Grid) -> float:
    """The variance of a unit field's component that the grid keeps (below 1 by what
    lies beyond the cut)."""
    weight = np.full(variances.shape[-1], 2.0)
    weight[0] = 1.0
    if grid.nx % 2 == 0:
        weight[-1] = 1.0
    return float(np.sum(weight * variances)) / (grid.nx * grid.ny * grid.nz)
