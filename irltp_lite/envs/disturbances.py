"""Seeded disturbances of the continuous UAV: wind gusts, sensing noise and actuation lag.

The paper evaluates in "high-noise operational theatres" without publishing its disturbance
model; this is our documented stand-in (docs/disturbances.md). Per control step ``dt``:

* Actuation lag, a first-order filter on the normalised command ``u`` (in [-1, 1]³)::

      u_eff' = u_eff + α (u - u_eff),   α = 1 - exp(-dt / lag_tau)

  so a unit step command reaches ``1 - exp(-k dt / lag_tau)`` after ``k`` steps.
* A wind gust ``w`` (m/s²) added to the acceleration, an Ornstein–Uhlenbeck process per axis
  sampled exactly::

      w' = ρ w + σ_i sqrt(1 - ρ²) ξ,   ρ = exp(-dt / gust_tau),   ξ ~ N(0, 1)

  with stationary std ``σ_i = gust_sigma`` on x and y and ``gust_vertical · gust_sigma`` on z,
  autocorrelation ``exp(-|Δt| / gust_tau)``; each episode starts from the stationary law.
* Sensing noise: the sensed position is the true one plus white ``N(0, position_noise²)`` per
  axis (the goal vector is read from it), each ray distance gets white ``N(0, ray_noise²)``.

`Disturbance` holds one episode's state and draws everything from the generator it is given
(the environment's ``np_random``), so the same seed gives the same flight. With the ``calm``
preset nothing is drawn and nothing changes: the flight is bit-identical to an undisturbed one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from irltp_lite.errors import InvalidInputError


@dataclass(frozen=True)
class DisturbanceConfig:
    """Strength of each disturbance; all zero is a calm flight.

    Attributes:
        gust_sigma: stationary std (m/s²) of each horizontal gust acceleration component.
        gust_tau: correlation time (s) of the gust process (its autocorrelation decays as
            ``exp(-|Δt| / gust_tau)``).
        gust_vertical: std of the vertical gust component as a fraction of ``gust_sigma``.
        position_noise: std (m) of the white noise on each axis of the sensed position.
        ray_noise: std (m) of the white noise on each ray distance (before clipping to range).
        lag_tau: time constant (s) of the first-order actuation lag; 0 means none.
    """

    gust_sigma: float = 0.0
    gust_tau: float = 1.0
    gust_vertical: float = 0.3
    position_noise: float = 0.0
    ray_noise: float = 0.0
    lag_tau: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise InvalidInputError(f"DisturbanceConfig.{f.name} must be >= 0, got {value!r}")
        if self.gust_tau <= 0:
            raise InvalidInputError(f"DisturbanceConfig.gust_tau must be > 0, got {self.gust_tau}")

    @property
    def is_calm(self) -> bool:
        """True when no disturbance acts (gusts, noise and lag all zero)."""
        return (
            self.gust_sigma == 0.0
            and self.position_noise == 0.0
            and self.ray_noise == 0.0
            and self.lag_tau == 0.0
        )


PRESETS: dict[str, DisturbanceConfig] = {
    "calm": DisturbanceConfig(),
    # Calibrated in docs/disturbances.md (benchmarks/bench_disturbances.py).
    "gusty": DisturbanceConfig(
        gust_sigma=1.75,
        gust_tau=2.0,
        gust_vertical=0.3,
        position_noise=0.3,
        ray_noise=0.3,
        lag_tau=0.15,
    ),
}


def resolve_disturbance(value: str | DisturbanceConfig | dict) -> DisturbanceConfig:
    """A `DisturbanceConfig` from a preset name (``"calm"``, ``"gusty"``), a config, or a dict
    of its fields (as `dataclasses.asdict` writes it into a ``config.json``).

    Raises:
        InvalidInputError: an unknown preset name or field, or another type.
    """
    if isinstance(value, DisturbanceConfig):
        return value
    if isinstance(value, dict):
        unknown = set(value) - {f.name for f in fields(DisturbanceConfig)}
        if unknown:
            raise InvalidInputError(f"unknown DisturbanceConfig fields {sorted(unknown)}")
        return DisturbanceConfig(**value)
    if isinstance(value, str) and value in PRESETS:
        return PRESETS[value]
    raise InvalidInputError(
        f"disturbance must be one of {sorted(PRESETS)} or a DisturbanceConfig, got {value!r}"
    )


_BLOCK = 4096  # standard normals drawn per generator call (one call per ~200 steps)


class Disturbance:
    """One episode of disturbances: the gust and lag states and the noise draws.

    Standard normals are drawn from ``rng`` in blocks of 4096 and used in order, which keeps the
    per-step cost low and the flight a function of the seed alone.

    Args:
        config: the disturbance strengths.
        dt: control period (s).
        rng: the generator every draw comes from (the environment's ``np_random``).
    """

    def __init__(self, config: DisturbanceConfig, dt: float, rng: np.random.Generator):
        self.config = config
        self.rng = rng
        c = config
        self.rho = math.exp(-dt / c.gust_tau)
        self.sigma = (c.gust_sigma, c.gust_sigma, c.gust_sigma * c.gust_vertical)
        self.innovation = math.sqrt(1.0 - self.rho * self.rho)
        self.alpha = 1.0 - math.exp(-dt / c.lag_tau) if c.lag_tau > 0 else 1.0
        self.gust = (0.0, 0.0, 0.0)
        self.command = (0.0, 0.0, 0.0)
        self._normals = np.empty(0)
        self._next = 0
        self.reset()

    def _draw(self, k: int) -> np.ndarray:
        """The next ``k`` standard normals (a view into the current block)."""
        if self._next + k > len(self._normals):
            self._normals, self._next = self.rng.standard_normal(_BLOCK), 0
        out = self._normals[self._next : self._next + k]
        self._next += k
        return out

    def reset(self) -> None:
        """Start an episode: the gust from its stationary law, the actuators at rest."""
        if self.config.gust_sigma > 0:
            xi = self._draw(3).tolist()
            self.gust = tuple(s * x for s, x in zip(self.sigma, xi, strict=True))
        else:
            self.gust = (0.0, 0.0, 0.0)
        self.command = (0.0, 0.0, 0.0)

    def actuate(self, ux: float, uy: float, uz: float) -> tuple[float, float, float]:
        """The command the actuators deliver this step (first-order lag of ``u``)."""
        if self.alpha == 1.0:
            return ux, uy, uz
        a, (ex, ey, ez) = self.alpha, self.command
        self.command = (ex + a * (ux - ex), ey + a * (uy - ey), ez + a * (uz - ez))
        return self.command

    def step_gust(self) -> tuple[float, float, float]:
        """The gust acceleration (m/s²) acting during this step; advances the OU process."""
        w = self.gust
        if self.config.gust_sigma > 0:
            xi = self._draw(3).tolist()
            rho, k = self.rho, self.innovation
            self.gust = tuple(
                rho * wi + s * k * x for wi, s, x in zip(w, self.sigma, xi, strict=True)
            )
        return w

    def sense_position(self, x: float, y: float, z: float) -> tuple[float, float, float]:
        """The sensed position: the true one plus white noise."""
        s = self.config.position_noise
        if s == 0.0:
            return x, y, z
        nx, ny, nz = self._draw(3).tolist()
        return x + s * nx, y + s * ny, z + s * nz

    def perturb_rays(self, rays: np.ndarray, ray_range: float) -> None:
        """Add ray noise in place to normalised distances ``rays`` (``distance / ray_range``),
        clipped back to [0, 1]."""
        s = self.config.ray_noise
        if s == 0.0:
            return
        rays += (s / ray_range) * self._draw(rays.size)
        np.maximum(rays, 0.0, out=rays)  # ufuncs: cheaper per call than np.clip
        np.minimum(rays, 1.0, out=rays)
