"""A point-mass UAV for the continuous 3D hex world: dynamics, collision checks, power, tracking.

The IRL-TP paper (§3.2) describes actions as "velocity or axial acceleration" commands and scores
policies by energy and flight time (§4, Tables 1–2) without publishing its simulator; this module
is our documented stand-in. The energy metric uses a momentum-theory quadrotor power model
(see `power`).

It stays whole: the dynamics, the collision checks, the power model and the tracking controller
share one state layout and one set of UAV parameters.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from irltp_lite.errors import InvalidInputError

GRAVITY = 9.81  # m/s²
E_Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class UAVParams:
    """Hyper-parameters of the point-mass UAV and of its power model.

    Attributes:
        dt: control period (s); one `step_point_mass` call advances time by ``dt``.
        max_accel: acceleration (m/s²) commanded by an action component of ±1.
        max_speed: speed limit (m/s); the velocity is scaled back onto this ball after each step.
        mass: take-off mass (kg), used only by the power model.
        drag: linear drag rate (1/s) in the dynamics: ``a = max_accel * action - drag * v``.
        air_density: ρ (kg/m³), sea level.
        rotor_area: total rotor disc area A (m²); default four rotors of radius 0.12 m.
        induced_factor: κ, induced-power correction over ideal momentum theory (Leishman: 1.15).
        profile_power: P_0 (W), blade-profile plus avionics power, taken constant.
        drag_area: C_D·A_f (m²), fuselage equivalent flat-plate area for the parasitic term.
    """

    dt: float = 0.1
    max_accel: float = 4.0
    max_speed: float = 5.0
    mass: float = 1.5
    drag: float = 0.1
    air_density: float = 1.225
    rotor_area: float = 4.0 * math.pi * 0.12**2
    induced_factor: float = 1.15
    profile_power: float = 10.0
    drag_area: float = 0.02

    def __post_init__(self) -> None:
        for name in ("dt", "max_accel", "max_speed", "mass", "air_density", "rotor_area"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise InvalidInputError(f"UAVParams.{name} must be positive, got {value}")
        for name in ("drag", "induced_factor", "profile_power", "drag_area"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise InvalidInputError(f"UAVParams.{name} must be >= 0, got {value}")

    @property
    def hover_power(self) -> float:
        """Power (W) to hover still: ``P_0 + κ (m g)^{3/2} / sqrt(2 ρ A)``."""
        return float(power(np.zeros(3), np.zeros(3), self))


def _clip_speed(vel: np.ndarray, max_speed: float) -> np.ndarray:
    speed = np.linalg.norm(vel, axis=-1, keepdims=True)
    return vel * np.minimum(1.0, max_speed / np.maximum(speed, 1e-12))


def step_point_mass(
    pos: np.ndarray,
    vel: np.ndarray,
    action: np.ndarray,
    params: UAVParams = UAVParams(),
    gust: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Advance the point mass by ``params.dt`` (semi-implicit Euler).

    ``a_cmd = max_accel * clip(action, -1, 1) - drag * v + w``; ``v' = clip_speed(v + a_cmd dt)``;
    ``p' = p + v' dt``. Gravity is assumed compensated by the thrust controller (it appears in
    the power model, not here).

    Args:
        pos: position ``(3,)`` or ``(N, 3)`` in metres.
        vel: velocity, same shape, m/s.
        action: normalised acceleration command, same shape, components in [-1, 1] (clipped).
        params: the UAV's parameters.
        gust: optional disturbance acceleration ``w`` (m/s², `irltp_lite.envs.disturbances`).

    Returns:
        ``(pos', vel', acc)`` with the same shapes; ``acc = (v' - v) / dt`` is the acceleration
        actually realised (after the speed limit), which the energy metric uses.
    """
    pos = np.asarray(pos, dtype=np.float64)
    vel = np.asarray(vel, dtype=np.float64)
    action = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    acc_cmd = params.max_accel * action - params.drag * vel
    if gust is not None:
        acc_cmd = acc_cmd + np.asarray(gust, dtype=np.float64)
    vel_new = _clip_speed(vel + acc_cmd * params.dt, params.max_speed)
    pos_new = pos + vel_new * params.dt
    return pos_new, vel_new, (vel_new - vel) / params.dt


def first_collision(
    world, p0: np.ndarray, p1: np.ndarray, max_step: float | None = None
) -> float | None:
    """Fraction ``t`` in [0, 1] along ``p0 -> p1`` of the first sub-sampled point that is not free.

    The segment is sampled at ``t = 0, 1/n, …, 1`` with consecutive points at most ``max_step``
    apart (default ``0.1 * world.layout.size``); a point is in collision when its cell Hex(p)
    leaves the grid or is an obstacle (`HexWorld.points_free`).

    Args:
        world: a `irltp_lite.geo.world.HexWorld`.
        p0, p1: segment end points ``(3,)`` in metres.
        max_step: largest spacing (m) between checked points.

    Returns:
        The smallest colliding ``t``, or ``None`` when every sampled point is free.
    """
    p0 = np.asarray(p0, dtype=np.float64).reshape(3)
    p1 = np.asarray(p1, dtype=np.float64).reshape(3)
    step = 0.1 * world.layout.size if max_step is None else float(max_step)
    if not step > 0:
        raise InvalidInputError(f"max_step must be positive, got {max_step}")
    n = max(1, math.ceil(np.linalg.norm(p1 - p0) / step))
    t = np.linspace(0.0, 1.0, n + 1)
    bad = ~world.points_free(p0 + t[:, None] * (p1 - p0))
    if not bad.any():
        return None
    return float(t[np.argmax(bad)])


def trajectory_collision(world, positions: np.ndarray, max_step: float | None = None) -> int | None:
    """Index of the first step ``positions[i] -> positions[i+1]`` that is not free, or ``None``.

    The same sub-sampled test as `first_collision`, for a whole trajectory ``(T+1, 3)`` in one
    vectorised call: every step is sampled at ``n`` points (``n`` from the longest step), so
    consecutive checked points are at most ``max_step`` apart (default ``0.1 * size``).
    A collision at the very first point counts as step 0.
    """
    pts = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    step = 0.1 * world.layout.size if max_step is None else float(max_step)
    if not step > 0:
        raise InvalidInputError(f"max_step must be positive, got {max_step}")
    if len(pts) < 2:
        return None if world.points_free(pts).all() else 0
    seg = np.diff(pts, axis=0)
    n = max(1, math.ceil(float(np.linalg.norm(seg, axis=1).max()) / step))
    t = np.arange(1, n + 1) / n
    samples = pts[:-1, None, :] + t[None, :, None] * seg[:, None, :]  # (T, n, 3)
    bad = ~world.points_free(samples.reshape(-1, 3)).reshape(len(seg), n).all(axis=1)
    if not world.points_free(pts[:1]).all():
        return 0
    if not bad.any():
        return None
    return int(np.argmax(bad))


def power(vel: np.ndarray, acc: np.ndarray, params: UAVParams = UAVParams()) -> np.ndarray:
    """Electrical power (W) of a quadrotor flying with velocity ``vel`` and acceleration ``acc``.

    Momentum-theory model (Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., 2006,
    ch. 2: ideal induced power ``T^{3/2} / sqrt(2 ρ A)``; the profile + induced + parasite split
    of Zeng, Xu & Zhang, "Energy minimization for wireless communication with rotary-wing UAV",
    IEEE Trans. Wireless Commun. 18(4), 2019)::

        F   = m (a + g e_z) + ½ ρ C_D A_f |v| v          (thrust vector: inertia, weight, drag)
        P   = P_0 + κ |F|^{3/2} / sqrt(2 ρ A) + max(0, F · v)

    ``P_0`` is constant profile/avionics power, the second term the induced power of the rotors
    at thrust ``|F|`` (hover-inflow approximation), the third the mechanical work rate of the
    thrust (climb, acceleration, and the parasitic drag ``½ ρ C_D A_f |v|³``); no energy is
    recovered when braking or descending. Hover: ``P_0 + κ (m g)^{3/2} / sqrt(2 ρ A)``
    (107.5 W with the defaults). ``acc`` is the realised acceleration (`step_point_mass`'s third
    output); the dynamics' linear ``drag`` is numerical damping of the point mass, separate from
    the aerodynamic drag area used here.

    Args:
        vel: velocities ``(3,)`` or ``(N, 3)``, m/s.
        acc: accelerations, same shape, m/s².
        params: mass and aerodynamic constants.

    Returns:
        Power ``()`` or ``(N,)`` in watts.
    """
    vel = np.asarray(vel, dtype=np.float64)
    acc = np.asarray(acc, dtype=np.float64)
    speed = np.linalg.norm(vel, axis=-1, keepdims=True)
    drag = 0.5 * params.air_density * params.drag_area * speed * vel
    thrust = params.mass * (acc + GRAVITY * E_Z) + drag
    induced = (
        params.induced_factor
        * np.linalg.norm(thrust, axis=-1) ** 1.5
        / math.sqrt(2.0 * params.air_density * params.rotor_area)
    )
    work = np.maximum(0.0, np.sum(thrust * vel, axis=-1))
    return params.profile_power + induced + work


def energy(
    velocities: np.ndarray, accelerations: np.ndarray, dt: float, params: UAVParams = UAVParams()
) -> float:
    """Energy metric (J): ``Σ_t P(v_t, a_t) · dt`` over a trajectory (see `power`).

    Args:
        velocities: ``(N, 3)`` m/s.
        accelerations: ``(N, 3)`` m/s².
        dt: time step (s).
        params: the power model's constants.
    """
    velocities = np.asarray(velocities, dtype=np.float64).reshape(-1, 3)
    accelerations = np.asarray(accelerations, dtype=np.float64).reshape(-1, 3)
    if velocities.shape != accelerations.shape:
        raise InvalidInputError(
            f"velocities {velocities.shape} and accelerations {accelerations.shape} differ"
        )
    if len(velocities) == 0:
        return 0.0
    return float(np.sum(power(velocities, accelerations, params)) * dt)


@dataclass(frozen=True)
class TrackingGains:
    """Gains of the `TrackingController`.

    Attributes:
        lookahead: pure-pursuit look-ahead distance along the path (m).
        cruise_speed: desired speed far from the goal (m/s).
        k_v: velocity-error gain (1/s): ``a = k_v (v_des - v) + k_p e_cross``.
        k_p: cross-track gain (1/s²), pulls the UAV back onto the path.
        brake_margin: fraction of ``max_accel`` budgeted for braking into the goal (speed profile
            ``v <= sqrt(2 · brake_margin · max_accel · remaining)``).
        gust_observer: gain β in [0, 1] of the disturbance observer that rejects gusts; 0 turns
            it off. Each step it measures ``ŵ_meas = (v - v_prev) / dt - (max_accel · u_prev -
            drag · v_prev)`` (what the last command does not explain), smooths
            ``ŵ += β (ŵ_meas - ŵ)`` and subtracts ``ŵ`` from the next command.
        position_smoothing: weight s in [0, 1) of the predicted position in the position
            estimate ``p̂ = s (p̂_prev + v dt) + (1 - s) p_sensed`` (0: the sensed position).
    """

    lookahead: float = 2.0
    cruise_speed: float = 3.0
    k_v: float = 2.0
    k_p: float = 1.0
    brake_margin: float = 0.5
    gust_observer: float = 0.0
    position_smoothing: float = 0.0

    def __post_init__(self) -> None:
        if not 0.0 <= self.gust_observer <= 1.0:
            raise InvalidInputError(
                f"TrackingGains.gust_observer must be in [0, 1], got {self.gust_observer}"
            )
        if not 0.0 <= self.position_smoothing < 1.0:
            raise InvalidInputError(
                f"TrackingGains.position_smoothing must be in [0, 1), got {self.position_smoothing}"
            )


class TrackingController:
    """Pure pursuit with a PD velocity loop along a waypoint polyline; actions in [-1, 1]³.

    The controller keeps the arc length ``progress`` of its projection on the path (never moving
    backwards, searching only a window ahead so a path folding back on itself cannot make it
    jump), aims at the point ``lookahead`` metres further on, and commands

        a = k_v (v_des - v) + k_p (p_closest - p) + drag · v,
        v_des = min(cruise, max_speed, sqrt(2 · brake_margin · max_accel · remaining)) · unit(target - p)

    scaled by ``1 / max_accel`` and clipped per axis. The speed profile can always brake to rest
    at the goal; an optional ``speed_profile`` caps ``v_des`` further along the path. With
    ``gains.gust_observer`` / ``gains.position_smoothing`` the controller estimates the gust and
    its position from what it senses and commands (see `TrackingGains`). One call costs a few
    microseconds: the per-step arithmetic on 3-vectors is plain Python, which beats numpy's
    per-call overhead at this size.

    Args:
        waypoints: polyline ``(K, 3)`` in metres, ``K >= 1``.
        params: the UAV (for ``max_accel``, ``max_speed``, ``drag``).
        gains: controller gains.
        speed_profile: optional ``(arc_lengths (M,), speeds (M,))``, increasing arc lengths (m)
            and the speed cap (m/s) there, interpolated linearly at the projection's arc length.
    """

    def __init__(
        self,
        waypoints: np.ndarray,
        params: UAVParams = UAVParams(),
        gains: TrackingGains = TrackingGains(),
        speed_profile: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        pts = np.asarray(waypoints, dtype=np.float64).reshape(-1, 3)
        if len(pts) == 0 or not np.isfinite(pts).all():
            raise InvalidInputError("TrackingController needs at least one finite waypoint")
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-9])
        self.waypoints = pts[keep]
        self.params = params
        self.gains = gains
        seg = np.diff(self.waypoints, axis=0)
        seg_len = np.linalg.norm(seg, axis=1)
        cum = np.concatenate([[0.0], np.cumsum(seg_len)])
        self.length = float(cum[-1])
        self._pts = [tuple(p) for p in self.waypoints.tolist()]
        self._seg = [tuple(d) for d in seg.tolist()]
        self._len = seg_len.tolist()
        self._cum = cum.tolist()
        self.speed_profile = None
        if speed_profile is not None:
            s_grid, v_grid = (np.asarray(a, dtype=np.float64).reshape(-1) for a in speed_profile)
            if len(s_grid) == 0 or s_grid.shape != v_grid.shape or np.any(np.diff(s_grid) < 0):
                raise InvalidInputError(
                    "speed_profile needs equal-length arc lengths (increasing) and speeds"
                )
            self.speed_profile = (s_grid, v_grid)
        self.reset()

    def reset(self) -> None:
        """Restart from the beginning of the path (and forget the gust and position estimates)."""
        self.progress, self._i = 0.0, 0
        self.gust_estimate = (0.0, 0.0, 0.0)
        self._estimate: tuple | None = None  # (p̂, v, u) of the last call

    def _seg_index(self, s: float) -> int:
        return min(max(bisect.bisect_right(self._cum, s) - 1, 0), max(len(self._seg) - 1, 0))

    def _point(self, s: float) -> tuple[float, float, float]:
        if not self._seg:
            return self._pts[0]
        s = min(max(s, 0.0), self.length)
        i = self._seg_index(s)
        f = (s - self._cum[i]) / self._len[i]
        (ax, ay, az), (dx, dy, dz) = self._pts[i], self._seg[i]
        return ax + f * dx, ay + f * dy, az + f * dz

    def point_at(self, s: float) -> np.ndarray:
        """Point ``(3,)`` at arc length ``s`` (clipped to ``[0, length]``)."""
        return np.array(self._point(float(s)))

    def project(self, pos: np.ndarray) -> float:
        """Arc length of the path point nearest ``pos`` at or after the current progress, among
        the segments starting within ``lookahead + 2 · max_speed`` metres of it."""
        if not self._seg:
            return 0.0
        px, py, pz = (float(v) for v in pos)
        horizon = self.progress + self.gains.lookahead + 2.0 * self.params.max_speed
        best_s, best_d = self.progress, math.inf
        i = self._i
        while i < len(self._seg) and self._cum[i] <= horizon:
            (ax, ay, az), (dx, dy, dz), ln = self._pts[i], self._seg[i], self._len[i]
            t = ((px - ax) * dx + (py - ay) * dy + (pz - az) * dz) / (ln * ln)
            s = max(self._cum[i] + min(max(t, 0.0), 1.0) * ln, self.progress)
            qx, qy, qz = self._point(s)
            d = (qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2
            if d < best_d:
                best_s, best_d = s, d
            i += 1
        return best_s

    def remaining(self, pos: np.ndarray) -> float:
        """Distance left: along the path from the projection, plus the gap to the path."""
        s = self.project(pos)
        return float(self.length - s + np.linalg.norm(self.point_at(s) - np.asarray(pos)))

    def _estimate_state(self, pos, vel) -> tuple[tuple, tuple]:
        """The position estimate for the sensed ``(pos, vel)``; updates the gust estimate."""
        g, p = self.gains, self.params
        pos = tuple(float(v) for v in pos)
        vel = tuple(float(v) for v in vel)
        if self._estimate is None:  # first call, or neither estimator is on
            return pos, vel
        prev_p, prev_v, prev_u = self._estimate
        if g.gust_observer > 0.0:
            b = g.gust_observer
            self.gust_estimate = tuple(
                w + b * ((v1 - v0) / p.dt - (p.max_accel * u - p.drag * v0) - w)
                for w, v1, v0, u in zip(self.gust_estimate, vel, prev_v, prev_u, strict=True)
            )
        s = g.position_smoothing
        if s > 0.0:
            pos = tuple(
                s * (q + v * p.dt) + (1.0 - s) * x for q, v, x in zip(prev_p, vel, pos, strict=True)
            )
        return pos, vel

    def __call__(self, pos: np.ndarray, vel: np.ndarray) -> np.ndarray:
        """Action ``(3,)`` in [-1, 1]³ for the sensed state ``(pos, vel)``; updates the progress
        (and the gust and position estimates)."""
        g, p = self.gains, self.params
        pos, vel = self._estimate_state(pos, vel)
        px, py, pz = pos
        vx, vy, vz = vel
        self.progress = self.project(pos)
        self._i = self._seg_index(self.progress) if self._seg else 0
        cx, cy, cz = self._point(self.progress)
        tx, ty, tz = self._point(self.progress + g.lookahead)
        ex, ey, ez = tx - px, ty - py, tz - pz
        dist = math.sqrt(ex * ex + ey * ey + ez * ez)
        gap = math.sqrt((cx - px) ** 2 + (cy - py) ** 2 + (cz - pz) ** 2)
        remaining = self.length - self.progress + gap
        # speed profile that can still brake to rest at the goal
        brake = math.sqrt(2.0 * g.brake_margin * p.max_accel * remaining)
        cap = min(g.cruise_speed, p.max_speed, brake)
        if self.speed_profile is not None:
            cap = min(cap, float(np.interp(self.progress, *self.speed_profile)))
        speed = cap / dist if dist > 1e-9 else 0.0
        out = []
        for e, v, c, q, w in zip(
            (ex, ey, ez), vel, (cx, cy, cz), pos, self.gust_estimate, strict=True
        ):
            a = g.k_v * (speed * e - v) + g.k_p * (c - q) + p.drag * v - w
            out.append(min(max(a / p.max_accel, -1.0), 1.0))
        if g.gust_observer > 0.0 or g.position_smoothing > 0.0:
            self._estimate = (pos, vel, tuple(out))
        return np.array(out)
