"""Shared fixtures: parsed model, kinematics, compiled MuJoCo model, facts file location."""
from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
FACTS = REPO.parent / 'shared' / 'nao' / 'nao_facts.yaml'


@pytest.fixture(scope='session')
def repo_root() -> Path:
    """Root of the source checkout."""
    return REPO


@pytest.fixture(scope='session')
def facts_path() -> Path:
    """``../shared/nao/nao_facts.yaml`` beside the clone (tests needing it skip if absent)."""
    if not FACTS.is_file():
        pytest.skip(f'facts file {FACTS} not present')
    return FACTS


@pytest.fixture(scope='session')
def robot_model():
    """The package URDF parsed once per session."""
    from nao_walk.description.robot_model import RobotModel
    return RobotModel.load()


@pytest.fixture(scope='session')
def kin(robot_model):
    """Kinematics of the package URDF."""
    from nao_walk.kinematics.body import Kinematics
    return Kinematics(robot_model)


@pytest.fixture(scope='session')
def mj_model():
    """The package URDF compiled by MuJoCo (fixed base)."""
    from nao_walk.description.mujoco_spec import spec_from_urdf
    return spec_from_urdf().compile()


@pytest.fixture(scope='session')
def model(robot_model):
    """The package URDF (``robot_model``) under the name the arm/leg tests use."""
    return robot_model


@pytest.fixture(scope='module')
def ik(request, model):
    """The solver under test, one per module: the module's ``IK_CLASS`` (ArmIk, LegIk) on the URDF."""
    return request.module.IK_CLASS(model)


@pytest.fixture(scope='module')
def geometry(request, model):
    """``{side: GEOMETRY_CLASS.from_model(model, side)}`` for the module's ``GEOMETRY_CLASS``
    (ArmGeometry, LegGeometry), both sides."""
    return {s: request.module.GEOMETRY_CLASS.from_model(model, s) for s in ('left', 'right')}
