"""The paper's forward-jumping reference: a friction-free deformable bouncing ball.

The ball (centre = desired hub position) moves forward at a constant speed and
bounces at reduced gravity g' = gamma g. It is released at the hover height
with no vertical speed, so gamma = 0 is a pure forward translation. In contact
(centre height z below the radius r) it deforms as a linear spring-damper per
unit mass, z'' = -g' + w_b^2 (r - z) - 2 zeta w_b z' (a Kelvin-Voigt ball);
friction-free: the forward speed never changes.

With zeta = 0 the motion is periodic and known in closed form: parabolic flights
and harmonic contacts about the static compression g'/w_b^2. The reference is
that closed form sampled every ``sample_dt`` and held by a first-order-hold
``TrajectorySource`` (C++); with zeta > 0 the contact phases are integrated.
"""

import dataclasses
import math

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.trajectories import PiecewisePolynomial

from smors_drake.control.references import REFERENCE_SIZE, attitudes_from_velocities
from smors_drake.layout import REFERENCE
from smors_drake.params import STANDARD_GRAVITY_MPS2
from smors_drake.yaml_io import spec

# The desired attitudes of the bouncing-ball reference (BouncingBallConfig.attitude says what each is).
ATTITUDES = ("velocity", "velocity_level_in_contact", "level", "velocity_transposed")


@dataclasses.dataclass
class BouncingBallConfig:
    """The ball that the hub follows (paper, section Experiments)."""

    gravity_fraction: float = spec(0.3, lo=0.0, hi=1.0)  # gamma: g' = gamma * 9.81 m/s^2 (Fig. 3: 0.3)
    forward_speed_mps: float = spec(2.5, lo=0.0, hi=10.0)  # constant speed along x_W
    release_height_m: float = spec(0.45, lo=0.05, hi=10.0)  # hover height of the release (ball centre) [m]
    ball_radius_m: float = spec(0.25, lo=0.01, hi=10.0)  # centre height at first touch [m] (< release height)
    contact_frequency_radps: float = spec(9.0, lo=0.1, hi=200.0)  # w_b = sqrt(k/m) of the ball in contact [rad/s]
    damping_ratio: float = spec(0.0, lo=0.0, hi=0.99)  # zeta of the contact; 0 = elastic (periodic bounces)
    start_time_s: float = spec(0.0, lo=0.0, hi=600.0)  # release time; the ball hovers (moving forward) before it [s]
    # Desired attitude. "velocity" (the paper): x_d along v_d everywhere, which swings the pitch
    # through twice the landing angle during each short contact. "velocity_level_in_contact": the
    # same pitch scaled by a quintic smoothstep of the ball's height, 1 above
    # ball_radius_m + level_band_m, 0 (level) in contact, so the legs land and push off level.
    # "level": R_d = I throughout (the legs always land and push off level). "velocity_transposed":
    # the transpose of "velocity"'s R_d, the other reading of the paper's printed frame (whose det is
    # -1): a pitch about y by minus the velocity's, nose up while descending, so the back arms land first.
    attitude: str = spec("velocity", choices=ATTITUDES)
    level_band_m: float = spec(0.05, lo=0.001, hi=1.0)  # [m] height band above first touch over which the pitch levels



class DeformableBall:
    """Closed-form (zeta = 0) or integrated (zeta > 0) vertical motion of the ball."""

    def __init__(self, config: BouncingBallConfig, g: float = STANDARD_GRAVITY_MPS2):
        self.c = config
        self.g = config.gravity_fraction * g

    # ---- closed forms (zeta = 0) ------------------------------------------------
    def fall_time(self) -> float:
        drop = self.c.release_height_m - self.c.ball_radius_m
        return math.sqrt(2 * drop / self.g) if self.g > 0 else math.inf

    def impact_speed(self) -> float:
        return self.g * self.fall_time() if self.g > 0 else 0.0

    def contact_duration(self) -> float:
        """Time in contact: harmonic motion about the static compression g'/w^2,
        entered and left at speed v_i: (pi + 2 atan(g' / (w v_i))) / w."""
        w, v = self.c.contact_frequency_radps, self.impact_speed()
        return (math.pi + 2 * math.atan2(self.g, w * v)) / w

    def bounce_period(self) -> float:
        return 2 * self.fall_time() + self.contact_duration()

    def max_compression(self) -> float:
        w, v = self.c.contact_frequency_radps, self.impact_speed()
        s = self.g / w**2
        return s + math.hypot(s, v / w)

    def energy_per_mass(self, z, zdot) -> np.ndarray:
        """Vertical mechanical energy per unit mass [J/kg]: flight + elastic."""
        pen = np.maximum(self.c.ball_radius_m - np.asarray(z), 0.0)
        return 0.5 * np.asarray(zdot) ** 2 + self.g * np.asarray(z) + 0.5 * self.c.contact_frequency_radps**2 * pen**2

    # ---- samples ---------------------------------------------------------------
    def vertical(self, t: np.ndarray):
        """(z, z', z'', z''') at times t [s] (after start_time the ball is released)."""
        c = self.c
        t = np.asarray(t, dtype=float) - c.start_time_s
        z = np.full(t.shape, c.release_height_m)
        zd, zdd, zddd = np.zeros(t.shape), np.zeros(t.shape), np.zeros(t.shape)
        if self.g <= 0:
            return z, zd, zdd, zddd
        if c.damping_ratio > 0:
            return self._vertical_integrated(t)
        T_f, T_c, P = self.fall_time(), self.contact_duration(), self.bounce_period()
        w, g, v_i, r = c.contact_frequency_radps, self.g, self.impact_speed(), c.ball_radius_m
        s = g / w**2
        released = t > 0
        tau = np.mod(t, P)
        fall = released & (tau < T_f)
        contact = released & (tau >= T_f) & (tau < T_f + T_c)
        rise = released & (tau >= T_f + T_c)
        # falling from rest at the release height
        tf = tau[fall]
        z[fall] = c.release_height_m - 0.5 * g * tf**2
        zd[fall] = -g * tf
        zdd[fall] = -g
        # contact: r - z = -s + A sin(w tc + phi) ... written as deviation about r - s
        tc = tau[contact] - T_f
        # x = z - (r - s): x(0) = s, x'(0) = -v_i, x'' = -w^2 x
        x = s * np.cos(w * tc) - (v_i / w) * np.sin(w * tc)
        xd = -s * w * np.sin(w * tc) - v_i * np.cos(w * tc)
        z[contact] = r - s + x
        zd[contact] = xd
        zdd[contact] = -(w**2) * x
        zddd[contact] = -(w**2) * xd
        # rising to the release height
        tr = tau[rise] - T_f - T_c
        z[rise] = r + v_i * tr - 0.5 * g * tr**2
        zd[rise] = v_i - g * tr
        zdd[rise] = -g
        return z, zd, zdd, zddd

    def _vertical_integrated(self, t):
        """The damped ball (zeta > 0), integrated; ``t`` is time since the release (<= 0: at rest)."""
        from scipy.integrate import solve_ivp

        c, g, w = self.c, self.g, self.c.contact_frequency_radps

        def f(_, y):
            pen = c.ball_radius_m - y[0]
            acc = -g + (w * w * pen - 2 * c.damping_ratio * w * y[1] if pen > 0 else 0.0)
            return [y[1], acc]

        tt = np.maximum(np.asarray(t, dtype=float), 0.0)
        grid, inverse = np.unique(tt, return_inverse=True)  # t_eval must be strictly increasing
        sol = solve_ivp(f, (0, max(grid[-1], 1e-9)), [c.release_height_m, 0.0], t_eval=grid, rtol=1e-10,
                        atol=1e-12, max_step=1e-3)
        z, zd = sol.y[0], sol.y[1]
        pen = c.ball_radius_m - z
        zdd = np.where(pen > 0, -g + w * w * pen - 2 * c.damping_ratio * w * zd, -g)
        zdd = np.where(grid > 0, zdd, 0.0)  # held at the release height before it
        zddd = np.gradient(zdd, grid) if len(grid) > 2 else np.zeros_like(grid)
        return z[inverse], zd[inverse], zdd[inverse], zddd[inverse]

    def in_contact(self, t) -> np.ndarray:
        z = self.vertical(t)[0]
        return z < self.c.ball_radius_m

    def contact_intervals(self, duration: float, dt: float = 1e-4) -> list[tuple[float, float]]:
        t = np.arange(0.0, duration + dt / 2, dt)
        return intervals(t, self.in_contact(t))


def intervals(t, mask) -> list[tuple[float, float]]:
    """[(start, end)] of the runs of True in ``mask`` sampled at times ``t``."""
    out, start = [], None
    for ti, m in zip(t, mask, strict=True):
        if m and start is None:
            start = ti
        elif not m and start is not None:
            out.append((float(start), float(ti)))
            start = None
    if start is not None:
        out.append((float(start), float(t[-1])))
    return out


def pitch_from_velocity(vx, vz, ax, az, jx, jz):
    """theta, theta', theta'' of R_d = R_y(theta) for a velocity in the x-z plane.

    attitude_from_velocity gives x_d along v, i.e. a pitch theta = -atan2(v_z, v_x);
    its body rate is w_d = [0, theta', 0].
    """
    n = vx * vx + vz * vz
    theta = -np.arctan2(vz, vx)
    num = vz * ax - vx * az  # d/dt atan2(vz, vx) = (vx az - vz ax)/n, negated
    theta_d = num / n
    num_d = vz * jx - vx * jz  # derivative of num (the ax az terms cancel)
    theta_dd = (num_d * n - num * 2 * (vx * ax + vz * az)) / (n * n)
    return theta, theta_d, theta_dd


def level_in_contact_weight(z, zd, zdd, radius, band):
    """(s, s', s''): the quintic smoothstep S(u), u = (z - radius) / band, and its time derivatives.

    S = 10u^3 - 15u^4 + 6u^5 on [0, 1] (0 below, 1 above): C2 in z, so the scaled pitch
    s theta has a continuous rate and acceleration wherever z(t) has.
    """
    u = np.clip((np.asarray(z) - radius) / band, 0.0, 1.0)
    S = u**3 * (10 - 15 * u + 6 * u * u)
    dS = 30 * u * u * (1 - u) ** 2
    ddS = 60 * u * (1 - u) * (1 - 2 * u)
    ud, udd = np.asarray(zd) / band, np.asarray(zdd) / band
    return S, dS * ud, ddS * ud * ud + dS * udd


def bouncing_ball_reference(ball: DeformableBall, p0, duration: float, tip_depth, sample_dt: float = 1e-3):
    """A ``PiecewisePolynomial`` (first-order hold) of the 36-vector reference.

    p_d = p0 + [v t, 0, z(t) - z0]; R_d follows v_d (paper; a proper rotation), its transpose with
    ``attitude = "velocity_transposed"``, or with ``attitude = "velocity_level_in_contact"`` its pitch times
    ``level_in_contact_weight``;
    w_d, wdot_d from the pitch rate; arm tips held at ``tip_depth``.
    """
    t = np.arange(0.0, duration + sample_dt, sample_dt)
    z, zd, zdd, zddd = ball.vertical(t)
    vx = ball.c.forward_speed_mps
    p0 = np.asarray(p0, dtype=float)
    X = np.zeros((REFERENCE_SIZE, len(t)))
    X[REFERENCE.slice("p_d")] = np.vstack([p0[0] + vx * t, np.full_like(t, p0[1]), p0[2] + z - ball.c.release_height_m])
    X[REFERENCE.slice("v_d")] = np.vstack([np.full_like(t, vx), np.zeros_like(t), zd])
    X[REFERENCE.slice("a_d")] = np.vstack([np.zeros_like(t), np.zeros_like(t), zdd])
    if ball.c.attitude in ("velocity", "velocity_transposed"):
        V = np.column_stack([np.full_like(t, vx), np.zeros_like(t), zd])
        R = attitudes_from_velocities(V)  # R_y(theta): its transpose is R_y(-theta), with rates negated
        sign = 1.0
        if ball.c.attitude == "velocity_transposed":
            R, sign = np.transpose(R, (0, 2, 1)), -1.0
        X[REFERENCE.slice("R_d")] = R.reshape(len(t), 9).T
        if vx > 0:
            _, th_d, th_dd = pitch_from_velocity(vx, zd, 0.0, zdd, 0.0, zddd)
            X[REFERENCE.slice("w_d")][1] = sign * th_d
            X[REFERENCE.slice("wdot_d")][1] = sign * th_dd
    elif ball.c.attitude == "velocity_level_in_contact":
        th, th_d, th_dd = (pitch_from_velocity(vx, zd, 0.0, zdd, 0.0, zddd) if vx > 0
                           else (np.zeros_like(t),) * 3)
        S, S_d, S_dd = level_in_contact_weight(z, zd, zdd, ball.c.ball_radius_m, ball.c.level_band_m)
        pitch = S * th
        for k in range(len(t)):
            X[REFERENCE.slice("R_d"), k] = RotationMatrix.MakeYRotation(pitch[k]).matrix().ravel()
        X[REFERENCE.slice("w_d")][1] = S_d * th + S * th_d
        X[REFERENCE.slice("wdot_d")][1] = S_dd * th + 2 * S_d * th_d + S * th_dd
    elif ball.c.attitude == "level":
        X[REFERENCE.slice("R_d")] = np.eye(3).ravel()[:, None]
    else:
        raise ValueError(f"attitude must be one of {ATTITUDES}, got {ball.c.attitude!r}")
    X[REFERENCE.slice("w_end_d")] = np.asarray(tip_depth, dtype=float)[:, None]
    return PiecewisePolynomial.FirstOrderHold(t, X)
