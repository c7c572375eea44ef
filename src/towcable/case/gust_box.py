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

import functools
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


#: ``x^mu K_mu(x)`` is taken as 0 beyond this (``e^-60`` of its peak and less).
FAR = 60.0
#: The table of ``x^mu K_mu(x)`` is this fine in ``log x`` from 1e-8 to :data:`FAR`
#: (linear interpolation there is within 1e-5 of the function's peak).
TABLE_POINTS = 4096


@functools.lru_cache(maxsize=32)
def _table(power: float, mu: float) -> tuple[FloatArray, FloatArray]:
    """``(log x, x^power K_mu(x))`` on :data:`TABLE_POINTS` points."""
    x = np.geomspace(1e-8, FAR, TABLE_POINTS)
    return np.log(x), np.exp(power * np.log(x) - x) * special.kve(mu, x)


def _h(mu: float, x: FloatArray) -> FloatArray:
    """``x^mu K_mu(x)`` for ``x >= 0`` (its limit ``2^(mu-1) Gamma(mu)`` at 0, mu > 0),
    from a table in ``log x`` (modified Bessel functions of fractional order are slow)."""
    return _tabled(mu, mu, x, 2.0 ** (mu - 1.0) * math.gamma(mu) if mu > 0 else np.inf)


def _x2h(mu: float, x: FloatArray) -> FloatArray:
    """``x^(2 + mu) K_mu(x)`` for ``x >= 0`` (0 at 0, for ``|mu| < 2 + mu``)."""
    return _tabled(2.0 + mu, mu, x, 0.0)


def _tabled(power: float, mu: float, x: FloatArray, at_zero: float) -> FloatArray:
    log_x, values = _table(power, mu)
    out = np.zeros_like(x)
    pos = (x > 0.0) & (x < FAR)
    out[pos] = np.interp(np.log(x[pos]), log_x, values)
    out[x <= 0.0] = at_zero
    return out


#: Wavelengths shorter than this many samples are left out (the cubic spline reproduces
#: longer ones to better than 1 %).
SHORTEST_WAVELENGTH_SAMPLES = 4.0

#: The vertical covariance is periodised over images out to this many scales ``l``
#: (beyond, ``x^mu K_mu(x)`` is below 1e-4 of its peak).
PERIODISE_SCALES = 12.0

#: The six entries ``(11, 22, 33, 12, 13, 23)`` of a cross-spectral tensor, in
#: :func:`line_cross_spectra` and :func:`plane_cross_spectra`'s first axis.
ENTRIES = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def line_cross_spectra(form: SpectrumForm, kx: FloatArray, dz: FloatArray) -> FloatArray:
    """Cross-spectra ``(6, len(kx), len(dz))`` [m/rad per unit variance] of the field on
    a vertical plane through the track: for each along-track wavenumber ``kx`` [rad/m]
    (two-sided), the covariance density of components ``i`` at a point and ``j`` ``dz``
    [m] above it (signed), entries :data:`ENTRIES` (east, north, up), the spectral tensor
    integrated over the cross-track and vertical wavenumbers (Hankel transforms in
    closed form).  Entry 13 is ``i`` times the value given (odd in ``dz``); 12 and 23
    vanish (odd in the cross-track wavenumber)."""
    ell, c0, s1, s2 = form.ell, form.c0, form.s1, form.s2
    gamma = np.sqrt(1.0 + (ell * kx) ** 2)[:, None]
    x = gamma * (np.abs(dz)[None, :] / ell)

    def scale(s: float) -> FloatArray:  # U_s = scale(s) h_(s-1)(x)
        nu = s - 1.0
        return (2.0 * math.pi / ell**2 * 2.0**-nu / math.gamma(s)) * gamma ** (-2 * nu)

    nu2 = s2 - 1.0
    u1, u2 = scale(s1) * _h(s1 - 1.0, x), scale(s2) * _h(nu2, x)
    c2 = scale(s2) * (gamma / ell) ** 2
    w_across = c2 * _h(nu2 - 1.0, x)  # integral ky^2 Q^-s2 e^(i kz dz)
    w_up = c2 * (_h(nu2 - 1.0, x) - _x2h(nu2 - 2.0, x))  # integral kz^2 Q^-s2 ...
    # integral kz Q^-s2 e^(i kz dz) = -i dU/d(dz): dU/dr = -scale (gamma / l) x h_(nu-1)
    slope = -scale(s2) * (gamma / ell) * x * _h(nu2 - 1.0, x) * np.sign(dz)[None, :]
    common = c0 * ell**3 * (u1 - u2)
    b = c0 * ell**5
    zero = np.zeros_like(common)
    return np.stack([common - (kx**2)[:, None] * b * u2, common - b * w_across,
                     common - b * w_up, zero, kx[:, None] * b * slope, zero])


def plane_cross_spectra(form: SpectrumForm, kx: FloatArray, ky: FloatArray,
                        dz: FloatArray) -> FloatArray:
    """Cross-spectra ``(6, len(kx), len(ky), len(dz))`` [m^2/rad^2 per unit variance]
    for each horizontal wavenumber ``(kx, ky)`` [rad/m] between a point and one ``dz``
    [m] above it (signed), entries :data:`ENTRIES`: the spectral tensor integrated over
    the vertical wavenumber in closed form.  Entries 13 and 23 are ``i`` times the
    values given (odd in ``dz``)."""
    ell, c0, s1, s2 = form.ell, form.c0, form.s1, form.s2
    kh2 = kx[:, None] ** 2 + ky[None, :] ** 2
    beta = np.sqrt(1.0 + ell**2 * kh2)[..., None]
    x = beta * (np.abs(dz) / ell)

    def scale(s: float) -> FloatArray:  # T_s = scale(s) h_(s - 1/2)(x)
        mu = s - 0.5
        return (2.0 * math.sqrt(math.pi) / (ell * math.gamma(s)) * 2.0**-mu) \
            * beta ** (-2 * mu)

    t2 = scale(s2) * _h(s2 - 0.5, x)
    common = c0 * ell**3 * (scale(s1) * _h(s1 - 0.5, x) - t2)
    b = c0 * ell**5
    # integral kz Q^-s2 e^(i kz dz) = -i dT/d(dz): dT/dr = -scale (beta / l) x h_(mu-1)
    slope = -scale(s2) * (beta / ell) * x * _h(s2 - 1.5, x) * np.sign(dz)
    kxx = kx[:, None, None]
    kyy = ky[None, :, None]
    return np.stack([common - kxx**2 * b * t2, common - kyy**2 * b * t2,
                     b * kh2[..., None] * t2, -kxx * kyy * b * t2,
                     kxx * b * slope, kyy * b * slope])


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
        kx: FloatArray = np.asarray(2.0 * math.pi * np.fft.rfftfreq(self.nx, self.dx),
                                    dtype=float)
        ky: FloatArray = np.asarray(2.0 * math.pi * np.fft.fftfreq(self.ny, self.dy),
                                    dtype=float) if self.ny > 1 else np.zeros(1)
        return kx, ky

    def cut(self) -> float:
        """The largest wavenumber kept along the sampled axes [rad/m]: wavelengths
        shorter than :data:`SHORTEST_WAVELENGTH_SAMPLES` samples are left out."""
        return 2.0 * math.pi / (SHORTEST_WAVELENGTH_SAMPLES * self.dx)


def _ldl(lam: FloatArray) -> FloatArray:
    """A lower-triangular ``L`` with ``L L^T = lam`` for symmetric positive
    semi-definite 3 x 3 matrices ``lam[..., 6]`` (:data:`ENTRIES`), ``(..., 3, 3)``:
    Cholesky with each pivot clipped at zero (a round-off negative pivot, or a
    component with no variance in a mode, gives a zero column)."""
    a11, a22, a33, a12, a13, a23 = (lam[..., e] for e in range(6))
    tiny = 1e-14 * (np.abs(a11) + np.abs(a22) + np.abs(a33))
    out = np.zeros((*lam.shape[:-1], 3, 3))
    l11 = np.sqrt(np.maximum(a11, 0.0))
    ok = l11 > np.sqrt(tiny)
    l21 = np.where(ok, a12 / np.where(ok, l11, 1.0), 0.0)
    l31 = np.where(ok, a13 / np.where(ok, l11, 1.0), 0.0)
    l22 = np.sqrt(np.maximum(a22 - l21**2, 0.0))
    ok = l22 > np.sqrt(tiny)
    l32 = np.where(ok, (a23 - l31 * l21) / np.where(ok, l22, 1.0), 0.0)
    l33 = np.sqrt(np.maximum(a33 - l31**2 - l32**2, 0.0))
    out[..., 0, 0], out[..., 1, 0], out[..., 2, 0] = l11, l21, l31
    out[..., 1, 1], out[..., 2, 1], out[..., 2, 2] = l22, l32, l33
    return out


@dataclass(frozen=True)
class ModeFactors:
    """The factor ``A`` (``(nz, ky kept, kx kept, 3, 3)``, single precision) of each kept
    mode's covariance, ``A A^T``, times ``nx ny`` (numpy's FFT scaling), and the kept
    indices along x and y (the rest lie beyond the cut)."""

    keep_x: NDArray[np.intp]
    keep_y: NDArray[np.intp]
    factor: NDArray[np.float32]


#: Modes whose factors are worked out at once (bounds the temporaries of a large box:
#: a chunk's covariances and spectra in double precision).
CHUNK_MODES = 1 << 21


def mode_factors(forms: tuple[SpectrumForm, SpectrumForm, SpectrumForm], grid: Grid
                 ) -> ModeFactors:
    """The modes' factors of a unit field whose components (east, north, up) have the
    scales of ``forms``: one form three times is the isotropic field with its
    cross-correlations; three different ones (the standards' low-altitude forms) give
    each component its own isotropic field's correlations, independent of the others."""
    kx, ky = grid.wavenumbers()
    kc = grid.cut() * (1.0 + 1e-12)
    keep_x = np.flatnonzero(np.abs(kx) <= kc)
    keep_y = np.flatnonzero(np.abs(ky) <= kc)
    factor = np.empty((grid.nz, keep_y.size, keep_x.size, 3, 3), dtype=np.float32)
    step = max(1, CHUNK_MODES // (keep_y.size * grid.nz))
    for start in range(0, keep_x.size, step):
        chunk = slice(start, min(start + step, keep_x.size))
        lam = _mode_covariances(forms, grid, kx[keep_x[chunk]], ky[keep_y])
        for k in range(grid.nz):  # a plane at a time: the float64 factor of all is large
            factor[k, :, chunk] = _ldl(lam[k]) * math.sqrt(grid.nx * grid.ny)
    return ModeFactors(keep_x, keep_y, factor)


def _mode_covariances(forms: tuple[SpectrumForm, SpectrumForm, SpectrumForm], grid: Grid,
                      kx: FloatArray, ky: FloatArray) -> FloatArray:
    """The 3 x 3 covariance (entries :data:`ENTRIES`) of every mode ``(nz, len(ky),
    len(kx), 6)`` at the along-track wavenumbers ``kx`` (times numpy's FFT scaling
    ``1 / (nx ny)``): the vertical cross-spectra periodised over the vertical period
    (the images' sum, so each mode's matrix is positive semi-definite) and transformed."""
    half = grid.nz // 2 + 1
    lags = np.arange(grid.nz, dtype=float)
    lags[half:] -= grid.nz  # signed: the circulant's second half lies below
    lags *= grid.dz
    dkx = 2.0 * math.pi / (grid.nx * grid.dx)
    isotropic = forms[0] == forms[1] == forms[2]
    entries = range(6) if isotropic else range(3)
    lam = np.zeros((grid.nz, ky.size, kx.size, 6))
    period = grid.nz * grid.dz
    for form in dict.fromkeys(forms):
        images = math.ceil(PERIODISE_SCALES * form.ell / period)
        gamma = np.sqrt(1.0 + (form.ell * kx) ** 2)
        cov = np.zeros((6, kx.size, ky.size, grid.nz))
        for n in range(-images, images + 1):
            # an image beyond PERIODISE_SCALES decorrelation lengths adds nothing
            near = np.flatnonzero(gamma * max(abs(n) - 0.5, 0.0) * period / form.ell
                                  < PERIODISE_SCALES * 5.0)
            if near.size == 0:
                continue
            if grid.ny == 1:
                part = line_cross_spectra(form, kx[near], lags + n * period)
                cov[:, near] += dkx * part[:, :, None, :]
            else:
                dky = 2.0 * math.pi / (grid.ny * grid.dy)
                cov[:, near] += dkx * dky * plane_cross_spectra(form, kx[near], ky,
                                                                lags + n * period)
        for e in entries:
            if not isotropic and forms[e] != form:
                continue
            odd = ENTRIES[e] in ((0, 2), (1, 2))  # i times the value: real-odd DFT
            spectrum = np.fft.fft(1j * cov[e] if odd else cov[e], axis=-1).real
            lam[..., e] = np.moveaxis(spectrum, -1, 0).transpose(0, 2, 1)
    return lam


def spline_prefilter(grid: Grid) -> FloatArray:
    """The cubic B-spline's response at the samples, ``(2 + cos(k d)) / 3`` per sampled
    axis, ``(1, ny, nx // 2 + 1)``: divided out so the spline passes through the field."""
    kx, ky = grid.wavenumbers()
    fx = (2.0 + np.cos(kx * grid.dx)) / 3.0
    fy = (2.0 + np.cos(ky * grid.dy)) / 3.0 if grid.ny > 1 else np.ones(1)
    return (fy[:, None] * fx[None, :])[None, :, :]


def white_noise(rng: np.random.Generator, grid: Grid, factors: ModeFactors
                ) -> NDArray[np.complex64]:
    """Three unit white noises on the grid, transformed (rfft over all axes), at the
    kept modes: ``(nz, ky kept, kx kept, 3)``, single precision."""
    from scipy import fft

    out = np.empty((grid.nz, factors.keep_y.size, factors.keep_x.size, 3),
                   dtype=np.complex64)
    for j in range(3):
        w = rng.standard_normal((grid.nz, grid.ny, grid.nx), dtype=np.float32)
        out[..., j] = fft.rfftn(w, axes=(0, 1, 2), workers=-1)[
            :, factors.keep_y][:, :, factors.keep_x]
    return out


def synthesize(noise: NDArray[np.complex64], factors: ModeFactors, grid: Grid,
               component: int, planes: int) -> NDArray[np.float32]:
    """The B-spline coefficients of a unit field's ``component`` from the kept modes'
    noise and factors: the lowest ``planes`` planes, ``(planes, ny, nx)``."""
    from scipy import fft

    spectrum = np.zeros((grid.nz, grid.ny, grid.nx // 2 + 1), dtype=np.complex64)
    prefilter = spline_prefilter(grid)[:, factors.keep_y][:, :, factors.keep_x]
    kept = np.einsum("zyxj,zyxj->zyx", factors.factor[..., component, :], noise)
    spectrum[np.ix_(np.arange(grid.nz), factors.keep_y, factors.keep_x)] = \
        kept / prefilter.astype(np.float32)
    field = fft.irfftn(spectrum, s=(grid.nz, grid.ny, grid.nx), axes=(0, 1, 2),
                       workers=-1)
    return np.ascontiguousarray(field[:planes], dtype=np.float32)


def _weights(grid: Grid, factors: ModeFactors) -> FloatArray:
    """How many modes each kept rfft column stands for (its conjugate too, but for 0)."""
    kx, _ = grid.wavenumbers()
    weight = np.where(kx[factors.keep_x] == 0.0, 1.0, 2.0)
    if grid.nx % 2 == 0:
        weight = np.where(factors.keep_x == grid.nx // 2, 1.0, weight)
    return weight


def _products(a: ModeFactors, b: ModeFactors) -> FloatArray:
    """Each mode's ``sum_j A_cj B_cj`` per component ``c``, in double precision (without
    a double copy of the factors)."""
    return np.einsum("...cj,...cj->...c", a.factor, b.factor, dtype=np.float64)


def plane_correlations(lower: ModeFactors, upper: ModeFactors, grid: Grid) -> FloatArray:
    """The correlation of each component of a unit field at two neighbouring planes,
    the lower from the factors ``lower``, the upper from ``upper`` (the same noise): (3,)."""
    m = np.fft.fftfreq(grid.nz) * grid.nz
    phase = np.cos(2.0 * math.pi * m / grid.nz)
    weight = _weights(grid, lower)
    cross = np.einsum("zyxc,x,z->c", _products(lower, upper), weight, phase)
    var = np.sqrt(np.einsum("zyxc,x->c", _products(lower, lower), weight)
                  * np.einsum("zyxc,x->c", _products(upper, upper), weight))
    return np.where(var > 0, cross / np.where(var > 0, var, 1.0), 0.0)


def retained_variance(factors: ModeFactors, grid: Grid) -> FloatArray:
    """The variance of each component of a unit field that the grid keeps (below 1 by
    what lies beyond the cut): (3,)."""
    total = np.einsum("zyxc,x->c", _products(factors, factors), _weights(grid, factors))
    return np.asarray(total / (grid.nx * grid.ny * grid.nz), dtype=float)
