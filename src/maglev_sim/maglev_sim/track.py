"""Track (guideway) irregularity excitation for the maglev vehicle models.

Pure numpy, no ROS. A scenario's ``track:`` mapping is parsed by
:func:`load_track` into a :class:`Track`, the superposition of its
components. The simulator calls :meth:`Track.tabulate` once per run and then
evaluates the resulting :class:`TrackTable` at every control point each
physics step: each control point sees the track at its own longitudinal
position ``x_k(t) = v t + x_k0``.

Sign conventions (vehicle frame: x along travel, y left, z down)
-----------------------------------------------------------------
* ``z`` (vertical irregularity ``h``), m, **positive downward**: a positive
  value means the rail surface lies lower than nominal, away from a magnet
  that hangs below it, so the levitation gap grows:
  ``gap = delta0 + z_magnet - h``.  A positive ``depth`` of a local defect is
  such a dip.
* ``y`` (lateral alignment irregularity), m, **positive to the left**.
* Slopes are ``d/dx`` along the track (m/m); the time rate seen by a point
  moving at speed ``v`` is ``v * slope``.
* Rails are indexed ``0 = left``, ``1 = right``.

YAML schema
-----------
::

    track:
      components:                    # optional; absent/empty -> smooth track
        - type: harmonic             # h = amplitude * sin(2 pi x / wavelength + phase)
          direction: vertical        # vertical | lateral
          wavelength: 100.0          # m, > 0
          amplitude: 1.0e-3          # m
          phase: 0.0                 # rad, optional (default 0)
          rails: [left, right]       # optional (default both)
          start: 1000.0              # m, optional: only a section of track is irregular,
          end: 2000.0                # m, optional  faded in and out by (1 - cos)/2 ramps
          taper: 100.0               # m, optional ramp length (default one wavelength)
        - type: german_spectrum      # random sample of the German maglev track spectrum
          level: high                # low | high
          direction: vertical        # vertical | lateral (alignment)
          seed: 1                    # integer >= 0
          wavelength_min: 0.5        # m, optional (default 0.5)
          wavelength_max: 80.0       # m, optional (default 80), > wavelength_min
          n_harmonics: 2000          # optional (default 2000)
          rails: independent         # independent | identical | list of rails
        - type: local_defect         # vertical (1 - cos) dip centred on position
          position: 200.0            # m along the track
          depth: 0.015               # m, > 0 = rail surface dips (gap grows)
          length: 2.0                # m, > 0, total extent of the dip
          rails: [left, right]       # optional (default both)
        - type: beam_end_offset      # lateral (1 - cos)/2 ramp centred on position
          position: 150.0            # m along the track
          offset: 0.003              # m, > 0 = rail moves left after the ramp
          ramp_length: 0.5           # m, > 0
          rails: [left, right]       # optional (default both)

``rails`` is a list of ``left`` / ``right`` (or one of those names). For the
spectrum, ``independent`` gives each rail its own sample (shared
frequencies, independent phases) and ``identical`` applies one sample to
both; a list applies one shared sample to the listed rails only.

German maglev track spectrum
----------------------------
``S(Omega) = A Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))``
with Omega in rad/m, ``Omega_c = 0.8246``, ``Omega_r = 0.0206``; roughness
``A`` (m rad) is 4.032e-7 (low disturbance) / 1.08e-6 (high) for the
vertical profile and 2.119e-7 / 6.125e-7 for the alignment. Low disturbance
is always the *smaller* coefficient (one widely copied script swaps them).

Convention: ``S`` is treated as a **one-sided** density in m^2/(rad/m),
i.e. the variance is ``integral_0^inf S dOmega``. The spectrum is defined
for Omega >= 0 only, and the harmonic-superposition sample
``sum_k sqrt(2 S(Omega_k) dOmega_k) cos(Omega_k x + phi_k)`` reproduces
exactly that variance (each cosine of amplitude a has variance a^2/2). With
this convention the high-disturbance vertical sample over 0.5-80 m has an
RMS of about 3.4 mm (alignment 2.6 mm; low: 2.1 mm / 1.5 mm), matching
the few-millimetre irregularities of a real guideway; a two-sided reading
would inflate these by sqrt(2).

Sampling: the band ``[2 pi / wavelength_max, 2 pi / wavelength_min]`` is cut
into ``n_harmonics`` logarithmically spaced bins; each harmonic sits at a
uniformly random frequency inside its bin (this keeps the sample aperiodic
over any practical track length and makes the expected bin power the exact
bin integral). Frequencies and phases come from
``numpy.random.default_rng([seed, d])`` with ``d = 0`` vertical and
``d = 1`` lateral, so the vertical and lateral samples of one seed are
independent. Draw order: bin offsets, then left phases, then right phases;
the ``identical`` mode reuses the left phases, so its sample equals the left
rail of the ``independent`` mode.

Tabulation and interpolation
----------------------------
:meth:`Track.tabulate` stores exact values and exact slopes on a uniform
grid. :class:`TrackTable` interpolates them with a cubic Hermite spline
(:func:`hermite`), so value and slope are both continuous and the slope is
the derivative of the interpolated value. The grid must resolve the
shortest feature (at least 4 points per shortest wavelength or length).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "OMEGA_C",
    "OMEGA_R",
    "ROUGHNESS",
    "Track",
    "TrackError",
    "TrackTable",
    "german_psd",
    "hermite",
    "load_track",
]

OMEGA_C = 0.8246  # rad/m, German maglev spectrum cutoff
OMEGA_R = 0.0206  # rad/m
ROUGHNESS: dict[tuple[str, str], float] = {  # (direction, level) -> A, m rad
    ("vertical", "low"): 4.032e-7,
    ("vertical", "high"): 1.08e-6,
    ("lateral", "low"): 2.119e-7,
    ("lateral", "high"): 6.125e-7,
}
RAILS = ("left", "right")
DIRECTIONS = ("vertical", "lateral")
MIN_POINTS_PER_FEATURE = 4
_CHUNK = 1 << 22  # elements per chunk of exact spectrum evaluation


class TrackError(ValueError):
    """Invalid track specification; names the offending field.

    ``source`` is where the spec came from (a file name or ``<scenario>``),
    ``field`` the dotted path, e.g. ``track.components[2].wavelength``.
    """

    def __init__(self, source: str, field: str, message: str) -> None:
        super().__init__(f"{source}: {field}: {message}")
        self.source = source
        self.field = field


def german_psd(omega: np.ndarray | float, roughness: float) -> np.ndarray:
    """One-sided German maglev track spectrum S(Omega), m^2/(rad/m)."""
    w2 = np.square(omega)
    return roughness * OMEGA_C**2 / ((w2 + OMEGA_R**2) * (w2 + OMEGA_C**2))


def hermite(
    f0: Any, m0: Any, f1: Any, m1: Any, t: Any, dx: float
) -> tuple[Any, Any]:
    """Cubic Hermite value and d/dx on one grid cell.

    ``f0, m0`` / ``f1, m1`` are value and slope at the cell's left / right
    node, ``t`` in [0, 1] the position inside the cell, ``dx`` the cell
    length. Plain arithmetic only, so it works on scalars and arrays and can
    be compiled as is (e.g. ``numba.njit(hermite)``).
    """
    t2 = t * t
    t3 = t2 * t
    value = (
        (2.0 * t3 - 3.0 * t2 + 1.0) * f0
        + (t3 - 2.0 * t2 + t) * dx * m0
        + (3.0 * t2 - 2.0 * t3) * f1
        + (t3 - t2) * dx * m1
    )
    slope = (
        (6.0 * t2 - 6.0 * t) * (f0 - f1) / dx
        + (3.0 * t2 - 4.0 * t + 1.0) * m0
        + (3.0 * t2 - 2.0 * t) * m1
    )
    return value, slope


# --------------------------------------------------------------------------
# Components
# --------------------------------------------------------------------------


class _Component:
    """One additive irregularity on one direction and a subset of rails."""

    direction: str
    rails: tuple[bool, bool]

    @property
    def shortest_length(self) -> float:
        """Shortest length scale (m) the tabulation grid must resolve."""
        raise NotImplementedError

    def exact(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        """Value and slope at positions ``x`` on one rail (0 if not applied)."""
        if not self.rails[rail]:
            return np.zeros_like(x), np.zeros_like(x)
        return self._profile(x, rail)

    def grid(self, x0: float, dx: float, n: int, rail: int) -> tuple[np.ndarray, np.ndarray]:
        """Value and slope on the uniform grid ``x0 + dx * arange(n)``."""
        return self.exact(x0 + dx * np.arange(n), rail)

    def _profile(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


@dataclass(frozen=True)
class _Harmonic(_Component):
    direction: str
    rails: tuple[bool, bool]
    wavelength: float
    amplitude: float
    phase: float

    @property
    def shortest_length(self) -> float:
        return self.wavelength

    start: float = -math.inf  # m, the section begins (tapered in around here)
    end: float = math.inf  # m, the section ends
    taper: float = 0.0  # m, length of the (1 - cos)/2 ramps at both section ends

    def _profile(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        k = 2.0 * math.pi / self.wavelength
        arg = k * x + self.phase
        window, window_slope = self._window(x)
        sine, cosine = np.sin(arg), np.cos(arg)
        return self.amplitude * window * sine, self.amplitude * (window_slope * sine + window * k * cosine)

    def _window(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """1 inside the section, 0 outside, smooth ramps between (value and d/dx)."""
        rise, rise_slope = _smooth_step(x, self.start, self.taper)
        fall, fall_slope = _smooth_step(x, self.end, self.taper)
        return rise * (1.0 - fall), rise_slope * (1.0 - fall) - rise * fall_slope


@dataclass(frozen=True)
class _LocalDefect(_Component):
    """Vertical dip ``depth (1 - cos(2 pi s / length)) / 2`` over ``length``."""

    rails: tuple[bool, bool]
    position: float
    depth: float
    length: float
    direction: str = "vertical"

    @property
    def shortest_length(self) -> float:
        return self.length

    def _profile(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        s = x - (self.position - 0.5 * self.length)
        inside = (s > 0.0) & (s < self.length)
        k = 2.0 * math.pi / self.length
        value = np.where(inside, 0.5 * self.depth * (1.0 - np.cos(k * s)), 0.0)
        slope = np.where(inside, 0.5 * self.depth * k * np.sin(k * s), 0.0)
        return value, slope


@dataclass(frozen=True)
class _BeamEndOffset(_Component):
    """Lateral step ``offset`` smoothed by a (1 - cos)/2 ramp of ``ramp_length``."""

    rails: tuple[bool, bool]
    position: float
    offset: float
    ramp_length: float
    direction: str = "lateral"

    @property
    def shortest_length(self) -> float:
        return self.ramp_length

    def _profile(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        step, step_slope = _smooth_step(x, self.position, self.ramp_length)
        return self.offset * step, self.offset * step_slope


def _smooth_step(x: np.ndarray, centre: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """A (1 - cos)/2 rise from 0 to 1 over ``length`` centred on ``centre``: value and d/dx.

    ``centre = -inf`` is a step that has always happened (1 everywhere), ``+inf`` one
    that never happens (0 everywhere).
    """
    if math.isinf(centre):
        return np.full_like(x, 1.0 if centre < 0 else 0.0), np.zeros_like(x)
    s = np.clip((x - centre) / length + 0.5, 0.0, 1.0)
    inside = (s > 0.0) & (s < 1.0)
    return 0.5 * (1.0 - np.cos(math.pi * s)), np.where(inside, 0.5 * math.pi / length * np.sin(math.pi * s), 0.0)


@dataclass(frozen=True, eq=False)
class _Spectrum(_Component):
    """Harmonic-superposition sample of the German maglev track spectrum."""

    direction: str
    rails: tuple[bool, bool]
    omega: np.ndarray  # (N,) rad/m
    amplitude: np.ndarray  # (N,) m
    phases: np.ndarray  # (2, N) rad, per rail
    wavelength_min: float

    @property
    def shortest_length(self) -> float:
        return self.wavelength_min

    def _profile(self, x: np.ndarray, rail: int) -> tuple[np.ndarray, np.ndarray]:
        """Direct cosine sum, chunked to bound memory."""
        flat = x.ravel()
        value = np.empty_like(flat)
        slope = np.empty_like(flat)
        step = max(1, _CHUNK // self.omega.size)
        for i in range(0, flat.size, step):
            arg = np.outer(flat[i : i + step], self.omega) + self.phases[rail]
            value[i : i + step] = np.cos(arg) @ self.amplitude
            slope[i : i + step] = -(np.sin(arg) @ (self.amplitude * self.omega))
        return value.reshape(x.shape), slope.reshape(x.shape)

    def grid(self, x0: float, dx: float, n: int, rail: int) -> tuple[np.ndarray, np.ndarray]:
        """Fast uniform-grid evaluation as one complex matrix product.

        With ``j = p B + q``: ``exp(i Omega (x0 + j dx))`` factors into a
        (P, N) block-start matrix times an (N, B) in-block matrix, turning
        n*N cosines into (P + B)*N exponentials and a BLAS product.
        """
        if not self.rails[rail]:
            return np.zeros(n), np.zeros(n)
        block = max(1, math.isqrt(n))
        starts = x0 + dx * block * np.arange(-(-n // block))
        head = self.amplitude * np.exp(1j * (np.outer(starts, self.omega) + self.phases[rail]))
        tail = np.exp(1j * np.outer(self.omega, dx * np.arange(block)))
        both = np.vstack([head, head * (1j * self.omega)]) @ tail
        half = both.shape[0] // 2
        return both[:half].real.ravel()[:n], both[half:].real.ravel()[:n]


# --------------------------------------------------------------------------
# Track and table
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class TrackTable:
    """Track irregularities tabulated on a uniform grid for fast lookup.

    Grid node ``j`` is at ``x0 + j dx``; ``vertical``/``lateral`` hold values
    (m) and ``vertical_slope``/``lateral_slope`` exact d/dx, all shape
    (2, n) with row 0 = left rail, row 1 = right rail. To interpolate in a
    compiled kernel: ``u = (x - x0) / dx``, ``j = min(int(u), n - 2)``,
    ``t = u - j`` and ``hermite(v[r, j], s[r, j], v[r, j+1], s[r, j+1], t, dx)``.
    Positions outside ``[x0, x_end]`` are an error, not an extrapolation.
    """

    x0: float
    dx: float
    vertical: np.ndarray
    vertical_slope: np.ndarray
    lateral: np.ndarray
    lateral_slope: np.ndarray

    @property
    def n(self) -> int:
        """Number of grid nodes."""
        return self.vertical.shape[1]

    @property
    def x_end(self) -> float:
        """Position of the last grid node."""
        return self.x0 + self.dx * (self.n - 1)

    def evaluate(
        self, x: np.ndarray, rail: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(z, dz_dx, y, dy_dx)`` at positions ``x`` on rails ``rail``.

        ``x`` and ``rail`` (0 = left, 1 = right) broadcast together.
        """
        x, rail = _points(x, rail)
        u = (x - self.x0) / self.dx
        # Written so that NaN positions fail the check too.
        if x.size and not (u.min() >= -1e-9 and u.max() <= self.n - 1 + 1e-9):
            raise ValueError(
                f"track position outside the tabulated range [{self.x0}, {self.x_end}] m: "
                f"got [{x.min()}, {x.max()}]"
            )
        j = np.clip(u.astype(np.int64), 0, self.n - 2)
        t = u - j
        z, dz = hermite(
            self.vertical[rail, j], self.vertical_slope[rail, j],
            self.vertical[rail, j + 1], self.vertical_slope[rail, j + 1], t, self.dx,
        )
        y, dy = hermite(
            self.lateral[rail, j], self.lateral_slope[rail, j],
            self.lateral[rail, j + 1], self.lateral_slope[rail, j + 1], t, self.dx,
        )
        return z, dz, y, dy


class Track:
    """Superposition of track irregularity components (smooth if empty)."""

    def __init__(self, components: Sequence[_Component] = ()) -> None:
        self.components: tuple[_Component, ...] = tuple(components)

    def vertical(self, x: np.ndarray, rail: np.ndarray) -> np.ndarray:
        """Exact vertical irregularity h (m, positive downward)."""
        return self._exact("vertical", x, rail)[0]

    def vertical_slope(self, x: np.ndarray, rail: np.ndarray) -> np.ndarray:
        """Exact dh/dx of the vertical irregularity."""
        return self._exact("vertical", x, rail)[1]

    def lateral(self, x: np.ndarray, rail: np.ndarray) -> np.ndarray:
        """Exact lateral alignment irregularity (m, positive left)."""
        return self._exact("lateral", x, rail)[0]

    def lateral_slope(self, x: np.ndarray, rail: np.ndarray) -> np.ndarray:
        """Exact d/dx of the lateral alignment irregularity."""
        return self._exact("lateral", x, rail)[1]

    def tabulate(self, x_start: float, x_end: float, dx: float) -> TrackTable:
        """Tabulate exact values and slopes on a grid covering [x_start, x_end]."""
        self._check_grid(x_start, x_end, dx)
        n = max(2, math.ceil((x_end - x_start) / dx - 1e-9) + 1)
        rows = {d: (np.zeros((2, n)), np.zeros((2, n))) for d in DIRECTIONS}
        for comp in self.components:
            values, slopes = rows[comp.direction]
            for rail in (0, 1):
                if comp.rails[rail]:
                    v, s = comp.grid(x_start, dx, n, rail)
                    values[rail] += v
                    slopes[rail] += s
        return TrackTable(
            x0=float(x_start), dx=float(dx),
            vertical=rows["vertical"][0], vertical_slope=rows["vertical"][1],
            lateral=rows["lateral"][0], lateral_slope=rows["lateral"][1],
        )

    def _check_grid(self, x_start: float, x_end: float, dx: float) -> None:
        for name, val in (("x_start", x_start), ("x_end", x_end), ("dx", dx)):
            if not math.isfinite(val):
                raise TrackError("tabulate", name, f"must be finite, got {val}")
        if dx <= 0.0:
            raise TrackError("tabulate", "dx", f"must be > 0, got {dx}")
        if x_end <= x_start:
            raise TrackError("tabulate", "x_end", f"must be > x_start = {x_start}, got {x_end}")
        for i, comp in enumerate(self.components):
            if dx * MIN_POINTS_PER_FEATURE > comp.shortest_length:
                raise TrackError(
                    "tabulate", "dx",
                    f"{dx} m does not resolve component {i} (shortest length "
                    f"{comp.shortest_length} m); need dx <= "
                    f"{comp.shortest_length / MIN_POINTS_PER_FEATURE} m",
                )

    def _exact(self, direction: str, x: np.ndarray, rail: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x, rail = _points(x, rail)
        value = np.zeros_like(x)
        slope = np.zeros_like(x)
        for comp in self.components:
            if comp.direction != direction:
                continue
            for r in (0, 1):
                sel = rail == r
                if sel.any():
                    v, s = comp.exact(x[sel], r)
                    value[sel] += v
                    slope[sel] += s
        return value, slope


def _points(x: Any, rail: Any) -> tuple[np.ndarray, np.ndarray]:
    """Broadcast positions and rail indices; reject bad rail indices."""
    x, rail = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(rail))
    if rail.size and not np.isin(rail, (0, 1)).all():
        raise ValueError("rail indices must be 0 (left) or 1 (right)")
    return x, rail.astype(np.int64)


# --------------------------------------------------------------------------
# Parsing and validation
# --------------------------------------------------------------------------


class _Fields:
    """Typed access to one mapping that records which keys were consumed."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, Mapping):
            raise TrackError(source, path, f"must be a mapping, got {type(data).__name__}")
        self.data, self.path, self.source = data, path, source
        self.used: set[str] = set()

    def error(self, key: str, message: str) -> TrackError:
        return TrackError(self.source, f"{self.path}.{key}", message)

    def raw(self, key: str, default: Any = ...) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is ...:
            raise self.error(key, "is required")
        return default

    def number(self, key: str, default: Any = ..., positive: bool = False) -> float:
        val = self.raw(key, default)
        if isinstance(val, bool) or not isinstance(val, (int, float)):
            raise self.error(key, f"must be a number, got {val!r}")
        if not math.isfinite(val):
            raise self.error(key, f"must be finite, got {val}")
        if positive and val <= 0.0:
            raise self.error(key, f"must be > 0, got {val}")
        return float(val)

    def integer(self, key: str, default: Any = ..., minimum: int = 0) -> int:
        val = self.raw(key, default)
        if isinstance(val, bool) or not isinstance(val, int) or val < minimum:
            raise self.error(key, f"must be an integer >= {minimum}, got {val!r}")
        return val

    def choice(self, key: str, allowed: Sequence[str], default: Any = ...) -> str:
        val = self.raw(key, default)
        if val not in allowed:
            raise self.error(key, f"must be one of {', '.join(allowed)}; got {val!r}")
        return val

    def rails(self, default: Any = RAILS) -> tuple[bool, bool]:
        val = self.raw("rails", default)
        names = [val] if isinstance(val, str) else val
        if not isinstance(names, (list, tuple)) or not names:
            raise self.error("rails", f"must be a non-empty list of {RAILS}, got {val!r}")
        for name in names:
            if name not in RAILS:
                raise self.error("rails", f"unknown rail {name!r}; allowed: left, right")
        return ("left" in names, "right" in names)

    def finish(self) -> None:
        unknown = sorted(str(k) for k in self.data if k not in self.used)
        if unknown:
            raise self.error(
                unknown[0], f"unknown key; allowed: {', '.join(sorted(self.used))}"
            )


def _harmonic(f: _Fields) -> _Harmonic:
    wavelength = f.number("wavelength", positive=True)
    start = f.number("start") if f.raw("start", None) is not None else -math.inf
    end = f.number("end") if f.raw("end", None) is not None else math.inf
    if start >= end:
        raise f.error("end", f"must be greater than start ({start}), got {end}")
    return _Harmonic(
        direction=f.choice("direction", DIRECTIONS),
        rails=f.rails(),
        wavelength=wavelength,
        amplitude=f.number("amplitude"),
        phase=f.number("phase", 0.0),
        start=start,
        end=end,
        taper=f.number("taper", wavelength, positive=True),
    )


def _local_defect(f: _Fields) -> _LocalDefect:
    return _LocalDefect(
        rails=f.rails(),
        position=f.number("position"),
        depth=f.number("depth"),
        length=f.number("length", positive=True),
    )


def _beam_end_offset(f: _Fields) -> _BeamEndOffset:
    return _BeamEndOffset(
        rails=f.rails(),
        position=f.number("position"),
        offset=f.number("offset"),
        ramp_length=f.number("ramp_length", positive=True),
    )


def _german_spectrum(f: _Fields) -> _Spectrum:
    level = f.choice("level", ("low", "high"))
    direction = f.choice("direction", DIRECTIONS)
    seed = f.integer("seed")
    lam_min = f.number("wavelength_min", 0.5, positive=True)
    lam_max = f.number("wavelength_max", 80.0, positive=True)
    if lam_min >= lam_max:
        raise f.error("wavelength_min", f"must be < wavelength_max = {lam_max}, got {lam_min}")
    n = f.integer("n_harmonics", 2000, minimum=1)
    mode = f.raw("rails", "independent")
    if mode in ("independent", "identical"):
        rails = (True, True)
    elif isinstance(mode, str) and mode not in RAILS:
        raise f.error("rails", f"must be independent, identical or a list of rails; got {mode!r}")
    else:
        rails = f.rails()

    rng = np.random.default_rng([seed, DIRECTIONS.index(direction)])
    edges = np.geomspace(2.0 * math.pi / lam_max, 2.0 * math.pi / lam_min, n + 1)
    width = np.diff(edges)
    omega = edges[:-1] + width * rng.random(n)
    phases = rng.uniform(0.0, 2.0 * math.pi, (2, n))
    if mode != "independent":
        phases[1] = phases[0]
    amplitude = np.sqrt(2.0 * german_psd(omega, ROUGHNESS[direction, level]) * width)
    return _Spectrum(direction, rails, omega, amplitude, phases, lam_min)


_BUILDERS = {
    "harmonic": _harmonic,
    "german_spectrum": _german_spectrum,
    "local_defect": _local_defect,
    "beam_end_offset": _beam_end_offset,
}


def _component(data: Any, path: str, source: str) -> _Component:
    f = _Fields(data, path, source)
    kind = f.choice("type", tuple(_BUILDERS))
    comp = _BUILDERS[kind](f)
    f.finish()
    return comp


def load_track(spec: Mapping | None, source: str = "<scenario>") -> Track:
    """Build a :class:`Track` from a scenario's ``track:`` mapping.

    ``None`` or ``{}`` gives a smooth track. Raises :class:`TrackError`
    naming the field for any unknown key, missing field, unknown type or
    rail, non-finite number or out-of-range value.
    """
    if spec is None:
        return Track()
    top = _Fields(spec, "track", source)
    items = top.raw("components", [])
    if items is None:
        items = []
    if not isinstance(items, (list, tuple)):
        raise top.error("components", f"must be a list, got {type(items).__name__}")
    top.finish()
    return Track(
        [_component(item, f"track.components[{i}]", source) for i, item in enumerate(items)]
    )
