"""Parameter tuning over the in-process closed loop (no rclpy): the case runner (one
(parameters, case) → metrics dict, parallel with multiprocessing), the parameter space, the
objective and a resumable CMA-ES run that writes the best set as a partial config/walk.yaml.

The case runner is the shared API for every tool that evaluates walking parameters:

    from nao_walk.tuning import Case, Push, run_cases
    metrics = run_cases([({'swing': {'step_height_m': 0.03}}, Case(seed=0, vx_mps=0.2))],
                        processes=2)
"""
from nao_walk.tuning.cases import METRICS, Case, CaseError, Push, run_case, run_cases
from nao_walk.tuning.objective import Objective
from nao_walk.tuning.optimizer import (TuneError, TuneResult, TuneSettings, Trial, Tuner,
                                       default_cases, write_best)
from nao_walk.tuning.space import DEFAULT_SPACE, Parameter, ParameterSpace, SpaceError

__all__ = ['Case', 'CaseError', 'DEFAULT_SPACE', 'METRICS', 'Objective', 'Parameter',
           'ParameterSpace', 'Push', 'SpaceError', 'Trial', 'TuneError', 'TuneResult',
           'TuneSettings', 'Tuner', 'default_cases', 'run_case', 'run_cases', 'write_best']
