"""DCM-style timed-command engine (thesis 4.4, Fig. 4.2-4.5), pure numpy.

Every actuator has two *channels*: a position target [rad] (LHand/RHand: opening 0..1)
and a stiffness [0..1] (0 = limp). Each channel holds an *anchor* (t_a [s], v_a) -- the
last value the engine reached -- and a time-ordered buffer of pending timed commands
(t_i [s], v_i). At engine time t the output is the linear interpolation

    v(t) = v_a + (v_1 - v_a) * (t - t_a) / (t_1 - t_a)      for t_a <= t < t_1,

where (t_1, v_1) is the earliest pending point; points with t_i <= t are consumed (they
become the anchor, "previous commands are deleted after their use"), and with nothing
pending the anchor value is held.

Definitions chosen here (documented, tested):

* **Engine time.** ``time`` is the t_now of the most recent :meth:`DcmEngine.step` (or the
  construction / :meth:`DcmEngine.reset` time). Commands are applied *at* ``time``.
* **Current value.** When a command reaches a channel, the channel is re-anchored at
  (``time``, value of its present plan at ``time``) -- i.e. the value the engine is
  sending to the motor (the commanded value, not a measured joint angle). The new
  motion therefore starts from where the old one was at the moment of reception.
  Re-anchoring never changes the old plan's future, so Merge keeps old motion exactly.
* **Combination modes** (times compared on the same channel; ties go to the new command):
  ClearAll drops every old pending point; Merge keeps old and new, sorted by time (stable,
  old before new at equal times, so the new value is the one held afterwards);
  ClearAfter drops old points at or after the first (earliest) new point; ClearBefore
  drops old points at or before the last (latest) new point. ClearAll with an empty point
  list clears the buffer and holds the current value (as on the DCM).
* **Past points** (t_i <= ``time``), late_policy ``"apply"`` (default): the command is
  honoured as if it had arrived in time -- the latest past point becomes the anchor
  (t_i, v_i), earlier past points are dropped, so the output jumps onto the commanded
  line (or to the last value if every point is past). A note says so. late_policy
  ``"reject"``: a command with any past point is rejected.
* **NaN value** = keep: that point is skipped for that actuator. A member whose values
  are all NaN is left untouched (its buffer is not combined with anything).
* **Bad commands** never raise: unknown actuator/alias/mode/channel, malformed or ragged
  lists, wrong list lengths, non-finite times or |t| > 1e9 s, +-inf values, too many points
  (> max_points, the DCM's 512) reject the whole command (atomic: nothing is applied);
  positions outside the joint limits and stiffness outside 0..1 are clamped. The result
  is a :class:`CommandResult` with a human-readable reason. :class:`DcmConfigError` is
  raised only for programmer errors in the constructor.

Command forms: :meth:`DcmEngine.set` (DCM ``set``), :meth:`DcmEngine.set_alias`
(time-separate), :meth:`DcmEngine.set_alias_mixed` (time-mixed),
:meth:`DcmEngine.command_trajectory` (JointTrajectory-like, ClearAfter by default) and
:meth:`DcmEngine.apply_alvalue` (the DCM's nested-list layout); parsing lives in
:mod:`nao_sim_bridge.dcm_commands`. Times are absolute engine seconds.
"""
from __future__ import annotations

import bisect
import math
from typing import Any, Mapping, Sequence

import numpy as np

from nao_sim_bridge.dcm_commands import (Channel, ClearAfter, ClearAll, ClearBefore,
                                         CommandRejected, CommandResult, Merge, Mode,
                                         build_alias_mixed, build_alias_separate, build_set,
                                         build_trajectory, floats, is_list, nao_aliases,
                                         parse_alvalue, parse_channel, parse_mode,
                                         validate_block)

__all__ = ["DcmEngine", "DcmConfigError", "CommandResult", "Mode", "Channel", "ClearAll",
           "Merge", "ClearAfter", "ClearBefore", "DCM_CYCLE_S", "LOLA_CYCLE_S", "MAX_POINTS",
           "nao_aliases"]

DCM_CYCLE_S = 0.010   # V3.3..V5 DCM cycle [s]
LOLA_CYCLE_S = 0.012  # V6 LoLA cycle [s]
MAX_POINTS = 512      # timed commands the DCM buffers per actuator


class DcmConfigError(ValueError):
    """Programmer error when building a :class:`DcmEngine` (names, limits, aliases, cycle)."""


class DcmEngine:
    """Timed-command interpolation for N actuators x 2 channels (position, stiffness).

    Args:
        names: actuator names (unique strings), e.g. ``nao_walk.description.robot_model.JOINT_NAMES``.
        lower, upper: position limits per actuator [rad] (lower <= upper).
        initial_positions: start targets [rad] (default: 0 clamped into the limits).
        initial_stiffness: start stiffness, scalar or per actuator, 0..1 (default 1).
        cycle_s: cycle period [s]; 0.010 (DCM, default) or 0.012 (LoLA); used by
            ``step()`` without an argument.
        t0: start time [s].
        late_policy: ``"apply"`` or ``"reject"`` for points at or before ``time``.
        max_points: buffer limit per channel (commands with more points are rejected,
            a combination exceeding it keeps the earliest points).
        aliases: initial aliases {name: member actuator names}.

    Raises:
        DcmConfigError: on inconsistent construction arguments.
    """

    def __init__(self, names: Sequence[str], lower: Sequence[float], upper: Sequence[float],
                 initial_positions: Sequence[float] | None = None,
                 initial_stiffness: float | Sequence[float] = 1.0, *,
                 cycle_s: float = DCM_CYCLE_S, t0: float = 0.0, late_policy: str = "apply",
                 max_points: int = MAX_POINTS,
                 aliases: Mapping[str, Sequence[str]] | None = None) -> None:
        names = tuple(names)
        if not names or not all(isinstance(n, str) and n for n in names):
            raise DcmConfigError("names must be a non-empty sequence of non-empty strings")
        if len(set(names)) != len(names):
            raise DcmConfigError("actuator names must be unique")
        n = len(names)
        lo = np.asarray(lower, dtype=float).reshape(-1)
        hi = np.asarray(upper, dtype=float).reshape(-1)
        if lo.shape != (n,) or hi.shape != (n,):
            raise DcmConfigError(f"lower/upper must have {n} entries")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo <= hi)):
            raise DcmConfigError("limits must be finite with lower <= upper")
        q0 = (np.clip(np.zeros(n), lo, hi) if initial_positions is None
              else np.asarray(initial_positions, dtype=float).reshape(-1))
        k0 = np.asarray(initial_stiffness, dtype=float)
        k0 = np.full(n, float(k0)) if k0.ndim == 0 else k0.reshape(-1)
        if q0.shape != (n,) or k0.shape != (n,):
            raise DcmConfigError(f"initial values must have {n} entries")
        if np.any(~np.isfinite(q0)) or np.any(q0 < lo) or np.any(q0 > hi):
            raise DcmConfigError("initial_positions must be finite and within the limits")
        if np.any(~np.isfinite(k0)) or np.any(k0 < 0.0) or np.any(k0 > 1.0):
            raise DcmConfigError("initial_stiffness must be within 0..1")
        if not (isinstance(cycle_s, (int, float)) and math.isfinite(cycle_s) and cycle_s > 0):
            raise DcmConfigError("cycle_s must be a positive number of seconds")
        if not math.isfinite(float(t0)):
            raise DcmConfigError("t0 must be finite")
        if late_policy not in ("apply", "reject"):
            raise DcmConfigError("late_policy must be 'apply' or 'reject'")
        if int(max_points) < 1:
            raise DcmConfigError("max_points must be >= 1")
        self._names = names
        self._n = n
        self._index = {name: i for i, name in enumerate(names)}
        self._lo = np.concatenate([lo, np.zeros(n)])
        self._hi = np.concatenate([hi, np.ones(n)])
        self._cycle_s = float(cycle_s)
        self._late_reject = late_policy == "reject"
        self._max_points = int(max_points)
        self._aliases: dict[str, tuple[int, ...]] = {}
        self._time = float(t0)
        self._bad_steps = 0
        self._init_state(np.concatenate([q0, k0]))
        for alias, members in (aliases or {}).items():
            res = self.create_alias(alias, members)
            if not res.accepted:
                raise DcmConfigError(res.reason)

    # ----------------------------------------------------------------- state
    def _init_state(self, values: np.ndarray) -> None:
        c = 2 * self._n
        self._at = np.full(c, self._time)            # anchor time [s]
        self._av = values.astype(float).copy()       # anchor value
        self._nt = np.full(c, np.inf)                # next pending time [s] (inf: none)
        self._nv = self._av.copy()                   # next pending value (= anchor if none)
        if getattr(self, '_qt', None) is None or any(self._qt):
            self._qt: list[list[float]] = [[] for _ in range(c)]   # pending times, ascending
            self._qv: list[list[float]] = [[] for _ in range(c)]
        self._out = self._av.copy()

    @property
    def names(self) -> tuple[str, ...]:
        return self._names

    @property
    def aliases(self) -> dict[str, tuple[str, ...]]:
        return {a: tuple(self._names[i] for i in m) for a, m in self._aliases.items()}

    @property
    def time(self) -> float:
        """Engine time [s]: t_now of the last step (or construction/reset)."""
        return self._time

    @property
    def cycle_s(self) -> float:
        return self._cycle_s

    @property
    def bad_steps(self) -> int:
        """Number of step() calls ignored for a non-finite or backwards time."""
        return self._bad_steps

    @property
    def lower(self) -> np.ndarray:
        return self._lo[: self._n].copy()

    @property
    def upper(self) -> np.ndarray:
        return self._hi[: self._n].copy()

    # ------------------------------------------------------------------ cycle
    def step(self, t_now: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Advance to ``t_now`` [s] (default ``time + cycle_s``); return (positions, stiffness).

        O(N) numpy work plus O(consumed points) Python work. A non-finite or backwards
        ``t_now`` is ignored (counted in ``bad_steps``) and the current values returned.
        """
        try:
            t = self._time + self._cycle_s if t_now is None else float(t_now)
        except (TypeError, ValueError):
            t = math.nan
        if not math.isfinite(t) or t < self._time:
            self._bad_steps += 1
            return self.current()
        for c in np.flatnonzero(self._nt <= t).tolist():
            qt, qv = self._qt[c], self._qv[c]
            k = bisect.bisect_right(qt, t)
            self._at[c], self._av[c] = qt[k - 1], qv[k - 1]
            del qt[:k], qv[:k]
            self._set_next(c)
        self._time = t
        # nt > t >= at, so nt - at > 0; with nothing pending nt = inf, nv = av -> hold.
        self._out = self._av + (self._nv - self._av) * ((t - self._at) / (self._nt - self._at))
        return self.current()

    def current(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions, stiffness) of the present plan at ``time`` (copies)."""
        return self._out[: self._n].copy(), self._out[self._n:].copy()

    def _set_next(self, c: int) -> None:
        if self._qt[c]:
            self._nt[c], self._nv[c] = self._qt[c][0], self._qv[c][0]
        else:
            self._nt[c], self._nv[c] = math.inf, self._av[c]

    def _eval(self, c: int) -> float:
        return float(self._av[c] + (self._nv[c] - self._av[c])
                     * ((self._time - self._at[c]) / (self._nt[c] - self._at[c])))

    def pending(self, name: str, channel: Channel | str = Channel.POSITION
                ) -> list[tuple[float, float]]:
        """Buffered future points (t [s], value) of one actuator channel (KeyError if unknown)."""
        c = self._index[name] + (self._n if Channel(channel) is Channel.STIFFNESS else 0)
        return list(zip(self._qt[c], self._qv[c]))

    def anchor(self, name: str, channel: Channel | str = Channel.POSITION) -> tuple[float, float]:
        """Interpolation start (t [s], value) of one actuator channel."""
        c = self._index[name] + (self._n if Channel(channel) is Channel.STIFFNESS else 0)
        return float(self._at[c]), float(self._av[c])

    def reset(self, positions: Sequence[float] | None = None,
              stiffness: float | Sequence[float] | None = None,
              t: float | None = None) -> CommandResult:
        """Drop every pending point and hold the given values from time ``t`` [s].

        ``None`` keeps the current values / time. Positions are clamped to the limits,
        stiffness to 0..1; ``t`` may go backwards (a simulation reset).
        """
        try:
            cur_q, cur_k = self.current()
            q = cur_q if positions is None else floats(positions, "reset positions").ravel()
            k = cur_k if stiffness is None else np.broadcast_to(
                floats(stiffness, "reset stiffness"), (self._n,)).ravel()
            tt = self._time if t is None else float(floats(t, "reset time"))
            if q.shape != (self._n,):
                raise CommandRejected(f"reset positions: expected {self._n} values, "
                                      f"got {q.size}")
            vals = np.concatenate([q, k])
            if not np.all(np.isfinite(vals)) or not math.isfinite(tt):
                raise CommandRejected("reset: values and time must be finite")
        except CommandRejected as e:
            return CommandResult(False, str(e))
        except Exception as e:  # malformed shapes etc.
            return CommandResult(False, f"reset: malformed arguments ({type(e).__name__}: {e})")
        self._time = tt
        return self.hold(vals)

    def hold(self, values: np.ndarray) -> CommandResult:
        """:meth:`reset` at the current time for a checked vector: ``values`` = (positions,
        stiffness), shape (2N,), finite floats (the caller guarantees it; the simulator's
        per-cycle set-points take this path). Clamped like :meth:`reset`."""
        clipped = np.clip(values, self._lo, self._hi)
        changed = clipped != values
        clamped = () if not changed.any() else tuple(
            f"{self._label(c)}: {values[c]:.6g} clamped to {clipped[c]:.6g}"
            for c in np.flatnonzero(changed).tolist())
        self._init_state(clipped)
        return CommandResult(True, "reset", clamped)

    def _label(self, c: int) -> str:
        return self._names[c % self._n] + ("/stiffness" if c >= self._n else "")

    # ---------------------------------------------------------------- aliases
    def create_alias(self, alias: str, members: Sequence[str]) -> CommandResult:
        """Define or redefine ``alias`` as the ordered actuator list ``members``."""
        try:
            if not isinstance(alias, str) or not alias:
                raise CommandRejected("alias name must be a non-empty string")
            if alias in self._index:
                raise CommandRejected(f"alias name {alias!r} is an actuator name")
            if not is_list(members):
                raise CommandRejected(f"alias {alias!r}: members must be a list of "
                                      f"actuator names")
            unknown = [m for m in members if not isinstance(m, str) or m not in self._index]
            if unknown:
                raise CommandRejected(f"alias {alias!r}: unknown actuator(s) {unknown!r}")
            if not members:
                raise CommandRejected(f"alias {alias!r}: needs at least one actuator")
            if len(set(members)) != len(members):
                raise CommandRejected(f"alias {alias!r}: an actuator appears twice")
        except CommandRejected as e:
            return CommandResult(False, str(e))
        self._aliases[alias] = tuple(self._index[m] for m in members)
        return CommandResult(True, f"alias {alias!r} = {list(members)!r}")

    # --------------------------------------------------------------- commands
    def set(self, name: str, points: Sequence[Sequence[float]], mode: Mode | str = ClearAll,
            channel: Channel | str = Channel.POSITION) -> CommandResult:
        """DCM ``set``: points [(t [s], value), ...] for an actuator, or the same points for
        every member of an alias."""
        return self._command(lambda: build_set(self._resolve, name, points), mode, channel)

    def set_alias(self, alias: str, times: Sequence[float], values: Sequence[Sequence[float]],
                  mode: Mode | str = ClearAll,
                  channel: Channel | str = Channel.POSITION) -> CommandResult:
        """DCM ``setAlias`` time-separate: one time list [s] shared by all members and one
        value list per member (``values[member][k]`` at ``times[k]``; NaN = keep)."""
        return self._command(lambda: build_alias_separate(self._resolve, alias, times, values),
                             mode, channel)

    def set_alias_mixed(self, alias: str, points: Sequence[Sequence[Sequence[float]]],
                        mode: Mode | str = ClearAll,
                        channel: Channel | str = Channel.POSITION) -> CommandResult:
        """DCM ``setAlias`` time-mixed: one list of (t [s], value) per member (NaN = keep)."""
        return self._command(lambda: build_alias_mixed(self._resolve, self._names, alias,
                                                       points), mode, channel)

    def command_trajectory(self, names: Sequence[str], times_from_start: Sequence[float],
                           values: Sequence[Sequence[float]], t_stamp: float,
                           mode: Mode | str = ClearAfter,
                           channel: Channel | str = Channel.POSITION) -> CommandResult:
        """JointTrajectory-like command: ``values[k][j]`` for joint ``names[j]`` at
        ``t_stamp + times_from_start[k]`` [s]; default ClearAfter (a new trajectory replaces
        the old one from its first point on). NaN entries keep that joint unchanged.
        Names must be actuators (not aliases), each at most once."""
        return self._command(lambda: build_trajectory(self._index, names, times_from_start,
                                                      values, t_stamp), mode, channel)

    def apply_alvalue(self, cmd: Sequence[Any],
                      channel: Channel | str = Channel.POSITION) -> CommandResult:
        """A command in the DCM's nested-list layout (see ``dcm_commands.parse_alvalue``)."""
        try:
            method, kwargs = parse_alvalue(cmd)
        except CommandRejected as e:
            return CommandResult(False, str(e))
        except Exception as e:
            return CommandResult(False, f"malformed DCM command ({type(e).__name__}: {e})")
        return getattr(self, method)(channel=channel, **kwargs)

    def _resolve(self, name: Any) -> tuple[int, ...]:
        if isinstance(name, str):
            if name in self._index:
                return (self._index[name],)
            if name in self._aliases:
                return self._aliases[name]
        raise CommandRejected(f"unknown actuator or alias {name!r}")

    def _command(self, build, mode: Any, channel: Any) -> CommandResult:
        """Validate every block of ``build()`` (vectorised per block), then apply all."""
        try:
            m, ch = parse_mode(mode), parse_channel(channel)
            staged, clamped, notes = [], [], []
            off = self._n if ch is Channel.STIFFNESS else 0
            for members, t, v in build():
                staged.extend(validate_block(np.asarray(members, dtype=np.intp) + off, t, v,
                                             self._lo, self._hi, self._time, self._late_reject,
                                             self._max_points, self._label, clamped, notes))
        except CommandRejected as e:
            return CommandResult(False, str(e))
        except Exception as e:  # never raise into the control loop
            return CommandResult(False, f"malformed command ({type(e).__name__}: {e})")
        for c, t, v in staged:
            self._apply(c, t, v, m, notes)
        reason = "accepted" + (" with clamping" if clamped else "")
        return CommandResult(True, reason, tuple(clamped), tuple(notes))

    def _apply(self, c: int, t: list[float], v: list[float], mode: Mode,
               notes: list[str]) -> None:
        """Combine validated, sorted points (t [s], v) into channel ``c`` at ``time``."""
        now = self._time
        at, av = now, self._eval(c)                 # re-anchor at the current value
        k = bisect.bisect_right(t, now)             # t[:k] are past points
        if k:
            at, av = t[k - 1], v[k - 1]
        ft, fv = t[k:], v[k:]
        qt, qv = self._qt[c], self._qv[c]           # old pending, all > now
        if mode is Mode.CLEAR_ALL:
            qt, qv = ft, fv
        elif mode is Mode.CLEAR_AFTER and t:        # kept old < t[0] <= new
            cut = bisect.bisect_left(qt, t[0])
            qt, qv = qt[:cut] + ft, qv[:cut] + fv
        elif mode is Mode.CLEAR_BEFORE and t:       # new <= t[-1] < kept old
            cut = bisect.bisect_right(qt, t[-1])
            qt, qv = ft + qt[cut:], fv + qv[cut:]
        elif mode is Mode.MERGE and ft:             # stable sort: old before new on ties
            pts = sorted(zip(qt + ft, qv + fv), key=lambda p: p[0])
            qt, qv = [p[0] for p in pts], [p[1] for p in pts]
        if len(qt) > self._max_points:
            notes.append(f"{self._label(c)}: buffer limit {self._max_points}, dropped "
                         f"{len(qt) - self._max_points} latest point(s)")
            qt, qv = qt[: self._max_points], qv[: self._max_points]
        self._qt[c], self._qv[c] = list(qt), list(qv)
        self._at[c], self._av[c] = at, av
        self._set_next(c)
        self._out[c] = self._eval(c)
