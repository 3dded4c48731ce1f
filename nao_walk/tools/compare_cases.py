"""One comparison case of ``nao_compare``: a strategy walking the simulated NAO in process.

:func:`run_case` builds :class:`nao_sim_bridge.sim_robot.SimRobot` (noise seed ``case.seed``,
sensor noise and 40 ms dead time as shipped) and :class:`nao_walk.controller.closed_loop.
WalkController` with the strategy's walking model (:func:`nao_walk.strategies.
install_strategy`) -- the same core objects the node graph runs -- commands ``vx`` at
``start_s``, optionally pushes the torso, and returns plain-number metrics:

- ``survived`` (no sim fall, no engine fall), ``fall_time_s``;
- ``v_true_mps``: slope of the torso x over the settled window (``settle_s`` after the start);
- ``drift_mps``: torso xy displacement over the walking time / time (in place);
- ``zmp_margin_m``: per cycle, signed distance of the ground-truth ZMP to the edge of the
  support polygon (convex hull of the floor contact points carrying > 1 N; > 0 inside);
  median and 5th percentile over the walking cycles;
- ``energy_j``: sum over cycles of sum_joints |tau_j omega_j| dt (actuator torque times joint
  velocity, sampled once per 10 ms cycle) and ``energy_j_per_m`` per metre of forward travel;
- ``compute_model_us``/``compute_cycle_us``: median wall time of the walking model update and
  of the whole controller cycle [us] (machine dependent: never part of the determinism check).

Everything except the compute times is a deterministic function of the case (lockstep sim).
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

WALK_LIMITS = {'gait': {'max_forward_speed_mps': 0.45}}   # the battery probes beyond the shipped limit


@dataclass(frozen=True)
class Case:
    """``kind``: 'walk' or 'push'; ``push_n``: force (x, y, z) [N] for ``push_duration_s`` at
    ``push_time_s`` [s]; ``walk_overrides``: walk.yaml sections for this strategy."""

    strategy: str
    kind: str
    seed: int
    vx: float
    duration_s: float
    start_s: float = 1.0
    settle_s: float = 3.0
    push_time_s: float = 0.0
    push_n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    push_duration_s: float = 0.1
    after_push_s: float = 2.5
    walk_overrides: tuple = field(default_factory=tuple)   # ((section, key, value), ...)
    tag: str = ''
    base: str = ''     # walking model (nao_walk.strategies) when ``strategy`` names a variant

    @property
    def key(self) -> str:
        return (f'{self.strategy}|{self.kind}|{self.tag}|seed{self.seed}|vx{self.vx:g}|'
                f'push{self.push_time_s:g}:{self.push_n[0]:g},{self.push_n[1]:g}')


def _overrides(case: Case) -> dict:
    out: dict = {s: dict(v) for s, v in WALK_LIMITS.items()}
    for section, key, value in case.walk_overrides:
        out.setdefault(section, {})[key] = value
    return out


def support_margin(points: np.ndarray, zmp: np.ndarray) -> float:
    """Signed distance [m] of ``zmp`` (2,) to the edge of the convex hull of ``points``
    (n, 2); > 0 inside, nan for fewer than 3 points or a degenerate hull."""
    from scipy.spatial import ConvexHull, QhullError
    if points.shape[0] < 3 or not np.all(np.isfinite(zmp)):
        return math.nan
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return math.nan
    eq = hull.equations                   # n . p + b <= 0 inside, |n| = 1
    return float(-np.max(eq[:, :2] @ zmp + eq[:, 2]))


def _contact_points(sim) -> np.ndarray:
    d, floor = sim.data, sim.sim.floor_geom
    n = d.ncon
    if n == 0:
        return np.zeros((0, 2))
    con = d.contact
    g = con.geom
    adr = con.efc_address
    on_floor = ((g[:, 0] == floor) | (g[:, 1] == floor)) & (adr >= 0)
    fn = np.where(on_floor, d.efc_force[np.maximum(adr, 0)], 0.0)
    return con.pos[fn > 1.0, :2]


def run_case(case: Case, trace: bool = False) -> dict:
    """Run one case (module docstring); returns its metrics as a JSON-ready dict (with
    ``trace``: also per-cycle t [s], ground-truth CoM and ZMP x/y [m] in world axes)."""
    from nao_sim_bridge.sim_config import SimConfig
    from nao_sim_bridge.sim_robot import SimRobot
    from nao_walk.controller.closed_loop import WalkController
    from nao_walk.controller.walk_config import WalkConfig
    from nao_walk.strategies import install_strategy

    wall0 = time.perf_counter()
    sim = SimRobot(SimConfig.load(noise_seed=int(case.seed)))
    ctl = WalkController(WalkConfig.load(_overrides(case)))
    model = install_strategy(ctl, case.base or case.strategy)
    model_us: list[float] = []
    inner_update = model.update

    def timed_update(*args, **kwargs):
        t0 = time.perf_counter()
        out = inner_update(*args, **kwargs)
        model_us.append((time.perf_counter() - t0) * 1e6)
        return out

    model.update = timed_update
    dt = sim.config.dcm_cycle_s
    end = case.start_s + case.duration_s
    if case.kind == 'push':
        end = min(end, case.push_time_s + case.push_duration_s + case.after_push_s)
    n = int(round(end / dt))
    t_log, torso, margin, power, cycle_us, com_zmp = [], [], [], [], [], []
    started, pushed, fall_t = False, False, None
    vadr = np.array([sim.model.jnt_dofadr[sim.model.joint(nm).id] for nm in sim.joint_names])
    for _ in range(n):
        s = sim.sensors
        t = s.stamp_s
        if not started and t >= case.start_s - 1e-9:
            if case.vx != 0.0:
                ctl.walker.set_command(case.vx)
            ctl.walker.request_start()
            started = True
        if case.kind == 'push' and not pushed and t >= case.push_time_s - 1e-9:
            sim.push(case.push_n, duration_s=case.push_duration_s)
            pushed = True
        c0 = time.perf_counter()
        out = ctl.step(t, s.joint_position, s.gyro, s.accel, s.fsr)
        cycle_us.append((time.perf_counter() - c0) * 1e6)
        sim.step(out.q, out.stiffness)
        gt = sim.ground_truth()
        t_log.append(t)
        torso.append(gt.torso_position[:2].copy())
        if trace:
            com_zmp.append((t, *gt.com[:2], *gt.zmp[:2]))
        if t >= case.start_s:
            margin.append(support_margin(_contact_points(sim), gt.zmp[:2]))
            d = sim.data
            power.append(float(np.sum(np.abs(d.qfrc_actuator[vadr] * d.qvel[vadr]))))
        if sim.fallen or out.targets.state.value == 'fallen':
            fall_t = t
            break
    t_arr, tor = np.asarray(t_log), np.asarray(torso)
    i0 = int(np.searchsorted(t_arr, case.start_s))
    walked = float(t_arr[-1] - t_arr[i0]) if t_arr.size > i0 else 0.0
    w = t_arr >= case.start_s + case.settle_s
    dist = float(tor[-1, 0] - tor[i0, 0]) if walked > 0 else 0.0
    energy = float(np.sum(power) * dt)
    m = np.asarray(margin, float)
    m = m[np.isfinite(m)]
    res = {'key': case.key, 'case': asdict(case), 'survived': fall_t is None,
           'fall_time_s': fall_t, 't_end_s': float(t_arr[-1]),
           'v_true_mps': float(np.polyfit(t_arr[w], tor[w, 0], 1)[0]) if w.sum() > 50 else math.nan,
           'drift_mps': float(np.hypot(*(tor[-1] - tor[i0])) / walked) if walked > 0 else math.nan,
           'dist_m': dist,
           'zmp_margin_median_m': float(np.median(m)) if m.size else math.nan,
           'zmp_margin_p5_m': float(np.percentile(m, 5)) if m.size else math.nan,
           'energy_j': energy,
           'energy_j_per_m': energy / dist if dist > 0.05 else math.nan,
           'compute_model_us': float(np.median(model_us)) if model_us else math.nan,
           'compute_cycle_us': float(np.median(cycle_us)) if cycle_us else math.nan,
           'wall_s': round(time.perf_counter() - wall0, 2)}
    if trace:
        arr = np.asarray(com_zmp, float)
        res['trace'] = {'t': arr[:, 0].tolist(), 'com': arr[:, 1:3].tolist(),
                        'zmp': np.where(np.isfinite(arr[:, 3:5]), arr[:, 3:5], np.nan).tolist()}
    return res


TIMING_KEYS = ('compute_model_us', 'compute_cycle_us', 'wall_s')


def deterministic(res: dict) -> dict:
    """The result without its machine-dependent timing fields, NaN as None (NaN != NaN, so
    equal results with an undefined figure would otherwise compare unequal)."""
    return {k: None if isinstance(v, float) and math.isnan(v) else v
            for k, v in res.items() if k not in TIMING_KEYS}
