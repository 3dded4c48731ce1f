"""Stiffness safety of the real-robot bridges (numpy only): ramps, controller watchdog, fall stop.

One :class:`StiffnessSupervisor` per bridge decides every cycle which stiffness goes to the motors.
Whatever it is asked to do, the stiffness it outputs never changes faster than a ramp:

    s_k = s_{k-1} + clip(target_k - s_{k-1}, -dt / ramp_down_s, +dt / ramp_up_s)       [1]

(``dt`` = time since the previous cycle [s], at most the nominal cycle ``cycle_s``, so a late cycle
never takes a bigger step; a fall uses ``fall_ramp_down_s``): a full 0 -> 1 change takes at least
``ramp_up_s`` and no cycle jumps. The first output is the *measured* stiffness.

States (``state``):

* ``ramp_up``: on start and when a silent controller answers again: target = the stiffness the
  controller asks for (initially ``start_stiffness``); positions are held where they were
  measured until commands arrive; becomes ``active`` once reached.
* ``active``: target = the commanded stiffness.
* ``hold``: the controller (which had sent at least one command) has been silent for more than
  ``silence_s``: the caller drops pending commands and holds the present set-points (``hold``
  flag of :meth:`StiffnessSupervisor.update`); after another ``hold_s`` of silence -> ramp_down.
* ``ramp_down``: target 0 (stop request, SIGINT/SIGTERM, silence, fall); -> ``off`` at 0.
* ``off``: stiffness 0. A stop is final (:attr:`finished`); after silence or a fall, the next
  command with the torso upright (|angle x|, |angle y| < ``fall_angle_rad``) ramps up again from
  the measured posture (the caller re-anchors on ``rearm``).

A fall = torso angle about x or y beyond ``fall_angle_rad`` (LoLA 'Angles', NAOqi AngleX/AngleY).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

STATES = ('ramp_up', 'active', 'hold', 'ramp_down', 'off')


class SafetyConfigError(ValueError):
    """Safety parameters out of range."""


@dataclass(frozen=True)
class SafetyConfig:
    """Safety parameters (ROS parameters of the same names on the bridges)."""

    ramp_up_s: float = 1.0           # time of a full 0 -> 1 stiffness ramp [s]
    ramp_down_s: float = 1.0         # time of a full 1 -> 0 ramp (stop, silence) [s]
    fall_ramp_down_s: float = 0.2    # 1 -> 0 after a detected fall [s]
    silence_s: float = 0.1           # controller silence before holding [s]
    hold_s: float = 0.5              # hold before ramping down [s]
    fall_angle_rad: float = 0.8727   # 50 deg torso tilt = fallen
    start_stiffness: float = 1.0     # target of the start ramp until the controller says otherwise

    def __post_init__(self) -> None:
        for name in ('ramp_up_s', 'ramp_down_s', 'fall_ramp_down_s', 'silence_s'):
            if not getattr(self, name) > 0:
                raise SafetyConfigError(f'{name} must be > 0, got {getattr(self, name)}')
        if self.hold_s < 0:
            raise SafetyConfigError('hold_s must be >= 0')
        if not 0.0 < self.fall_angle_rad < math.pi:
            raise SafetyConfigError('fall_angle_rad must be in (0, pi)')
        if not 0.0 <= self.start_stiffness <= 1.0:
            raise SafetyConfigError('start_stiffness must be in 0..1')


@dataclass(frozen=True)
class SafetyOutput:
    """What :meth:`StiffnessSupervisor.update` decided for one cycle."""

    stiffness: Array       # (n,) stiffness to send, 0..1
    hold: bool             # True on the cycle the hold starts: drop pending commands
    rearm: bool            # True on the cycle a new ramp-up starts: re-anchor at the measurement
    state: str
    reason: str            # why the present state was entered


class StiffnessSupervisor:
    """See the module docstring; ``n`` = number of actuators, ``cycle_s`` = nominal cycle [s]."""

    def __init__(self, config: SafetyConfig, n: int, cycle_s: float = 0.012) -> None:
        self.config = config
        self.n = int(n)
        self.cycle_s = float(cycle_s)
        self.state = 'ramp_up'
        self.reason = 'start'
        self._out: Array | None = None
        self._t: float | None = None
        self._last_command: float | None = None   # time of the latest controller message [s]
        self._silent_since: float | None = None
        self._fast_down = False
        self._stop = False

    # ---------------------------------------------------------------- inputs
    def command_seen(self, t: float) -> None:
        """The controller sent something (a command or an empty answer) at time ``t`` [s]."""
        self._last_command = t if self._last_command is None else max(self._last_command, t)

    def request_stop(self, reason: str = 'stop requested') -> None:
        """Ramp down and stay off (final)."""
        if not self._stop:
            self._stop = True
            self._enter('ramp_down', reason)

    @property
    def finished(self) -> bool:
        """A stop was requested and the stiffness is 0 everywhere."""
        return self._stop and self.state == 'off'

    @property
    def stiffness(self) -> Array | None:
        return None if self._out is None else self._out.copy()

    def _enter(self, state: str, reason: str) -> None:
        self.state, self.reason = state, reason

    # ---------------------------------------------------------------- cycle
    def update(self, t: float, measured_stiffness: Array, commanded_stiffness: Array,
               angles_rad: Array) -> SafetyOutput:
        """One cycle at time ``t`` [s]: ``measured_stiffness`` (n,) seeds the first output,
        ``commanded_stiffness`` (n,) is what the command engine asks for now, ``angles_rad`` =
        torso (x, y) angles [rad]."""
        c = self.config
        cmd = np.clip(np.nan_to_num(np.asarray(commanded_stiffness, dtype=float), nan=0.0),
                      0.0, 1.0)
        if self._out is None:
            self._out = np.clip(np.nan_to_num(np.asarray(measured_stiffness, dtype=float),
                                              nan=0.0), 0.0, 1.0).reshape(self.n)
            self._t = t
        dt = min(max(0.0, t - float(self._t)), self.cycle_s)
        self._t = t
        hold = rearm = False
        ax = np.abs(np.nan_to_num(np.asarray(angles_rad, dtype=float), nan=0.0))
        upright = bool(np.all(ax < c.fall_angle_rad))
        if not upright and self.state in ('ramp_up', 'active', 'hold'):
            self._fast_down = True
            self._enter('ramp_down', f'fall detected (torso angle {math.degrees(ax.max()):.0f} '
                                     f'deg)')
        silent = (self._last_command is not None
                  and t - self._last_command > c.silence_s + 1e-9)
        if self.state in ('ramp_up', 'active') and silent:
            self._enter('hold', f'controller silent for > {c.silence_s * 1e3:.0f} ms')
            self._silent_since = self._last_command
            hold = True
        elif self.state == 'hold':
            if not silent:
                self._enter('active', 'controller answers again')
            elif t - float(self._silent_since) > c.silence_s + c.hold_s + 1e-9:
                self._enter('ramp_down', f'controller silent for > '
                                         f'{(c.silence_s + c.hold_s) * 1e3:.0f} ms')
        elif (self.state == 'off' and not self._stop and upright and self._last_command is not None
              and self._last_command > float(self._silent_since)):
            self._fast_down = False
            self._enter('ramp_up', 'controller answers, torso upright')
            rearm = True
        target = cmd if self.state in ('ramp_up', 'active', 'hold') else np.zeros(self.n)
        down_s = c.fall_ramp_down_s if self._fast_down else c.ramp_down_s
        step = np.clip(target - self._out, -dt / down_s, dt / c.ramp_up_s)
        self._out = np.clip(self._out + step, 0.0, 1.0)
        if self.state == 'ramp_up' and np.allclose(self._out, target, atol=1e-9):
            self._enter('active', 'ramp done')
        elif self.state == 'ramp_down' and not np.any(self._out > 0.0):
            self._enter('off', self.reason)
            self._silent_since = t
        return SafetyOutput(self._out.copy(), hold, rearm, self.state, self.reason)
