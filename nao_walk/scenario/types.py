"""Data of a validated scenario: the commanded velocity, a push, a timeline event, the scenario
itself and the cursor that hands out its events in time order.

Built by :func:`nao_walk.scenario.spec.parse_scenario` (which also documents the YAML format);
frozen dataclasses and the Timeline cursor, without ROS. Times [s] are scenario time (0 = graph
ready), forces [N], velocities [m/s, rad/s], angles [rad].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable

from nao_walk.interfaces.push import PushFrame
from nao_walk.scenario.node_table import DEFAULT_SELECTION



@dataclass(frozen=True)
class CmdVel:
    """Commanded walking velocity (REP-103) [m/s, m/s, rad/s]."""

    vx_mps: float = 0.0
    vy_mps: float = 0.0
    wz_radps: float = 0.0

    @property
    def is_zero(self) -> bool:
        """All three components exactly 0 (standing command)."""
        return self.vx_mps == 0.0 and self.vy_mps == 0.0 and self.wz_radps == 0.0


@dataclass(frozen=True)
class Push:
    """A push of ``force_N`` [N] for ``duration_s`` [s] along ``vector`` (unit) in ``frame``."""

    force_N: float
    duration_s: float
    direction: str             # the name, or 'vector'
    vector: tuple[float, float, float]
    frame: str = 'heading'     # 'heading' | 'world'
    body: str = 'base_link'

    @property
    def impulse_Ns(self) -> float:
        """Impulse force x duration [N s]."""
        return self.force_N * self.duration_s

    def force_world(self, yaw_rad: float) -> tuple[float, float, float]:
        """Force [N] in world axes; heading frame rotated by the torso yaw [rad] about z."""
        x, y, z = (self.force_N * v for v in self.vector)
        if self.frame == 'world':
            return (x, y, z)
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
        return (c * x - s * y, s * x + c * y, z)

    def force_vector(self) -> tuple[float, float, float]:
        """Force [N] in the push's own axes (``frame``: heading or world)."""
        return tuple(self.force_N * v for v in self.vector)

    def frame_id(self) -> str:
        """WrenchStamped header.frame_id understood by the bridge (:mod:`nao_walk.interfaces.push`)."""
        return PushFrame(self.body, self.duration_s, self.frame).frame_id()


@dataclass(frozen=True)
class GoalCommand:
    """A goal pose for ``goal_walker`` [m, m, rad] in ``frame`` ('odom' or 'base_footprint')."""

    x_m: float
    y_m: float
    yaw_rad: float = 0.0
    frame: str = 'odom'


@dataclass(frozen=True)
class Event:
    """One timeline entry: exactly one of cmd_vel / push / stop / start / kill / goal."""

    t_s: float
    kind: str
    cmd_vel: CmdVel | None = None
    push: Push | None = None
    goal: GoalCommand | None = None
    node: str = ''             # kill: the node to SIGKILL
    index: int = 0             # position in the file (stable order at equal times)


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (see the module docstring for the file format)."""

    name: str
    duration_s: float
    events: tuple[Event, ...]
    description: str = ''
    clock_mode: str = 'lockstep'
    realtime_factor: float = 1.0
    sim: dict[str, Any] = field(default_factory=dict)
    params: dict[str, dict[str, Any]] = field(default_factory=dict)
    nodes: tuple[str, ...] = DEFAULT_SELECTION
    survive_window_s: float = 3.0
    goal_pose: tuple[float, float, float] | None = None

    @property
    def pushes(self) -> list[Event]:
        """The push events, in time order."""
        return [e for e in self.events if e.kind == 'push']

    def command_at(self, t_s: float) -> CmdVel:
        """Velocity command in force at scenario time ``t_s`` (piecewise constant, 0 before the
        first cmd_vel and after a stop)."""
        cmd = CmdVel()
        for ev in self.events:
            if ev.t_s > t_s:
                break
            if ev.kind == 'cmd_vel':
                cmd = ev.cmd_vel
            elif ev.kind == 'stop':
                cmd = CmdVel()
        return cmd

    def walking_interval(self) -> tuple[float, float] | None:
        """[t_begin, t_end] [s]: from the first non-zero command (or start event) to the last
        switch back to zero (stop / zero cmd_vel), or the end; None if never walking."""
        begin = end = None
        for ev in self.events:
            moving = ev.kind in ('start', 'goal') or (ev.kind == 'cmd_vel'
                                                      and not ev.cmd_vel.is_zero)
            if moving and begin is None:
                begin = ev.t_s
            if begin is not None:
                if moving:
                    end = None
                elif end is None and ev.kind in ('stop', 'cmd_vel'):
                    end = ev.t_s
        if begin is None:
            return None
        return (begin, self.duration_s if end is None else end)



class Timeline:
    """Hands out each event once, when the scenario time reaches it."""

    def __init__(self, events: Iterable[Event]) -> None:
        """``events`` in any order; equal times keep their file order (``Event.index``)."""
        self._events = sorted(events, key=lambda e: (e.t_s, e.index))
        self._next = 0

    def due(self, t_s: float) -> list[Event]:
        """Events with ``event.t_s <= t_s`` [s] (1 ns tolerance) not handed out before, in time
        order."""
        out = []
        while self._next < len(self._events) and self._events[self._next].t_s <= t_s + 1e-9:
            out.append(self._events[self._next])
            self._next += 1
        return out

    @property
    def remaining(self) -> int:
        """Number of events not handed out yet."""
        return len(self._events) - self._next
