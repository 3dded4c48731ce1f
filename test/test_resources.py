"""nao_walk.description.resources: runtime files found in the source tree and via NAO_WALK_SHARE."""
import shutil

import pytest

from nao_walk.description import resources
from nao_walk.description.robot_model import RobotModel


def test_source_tree_layout(repo_root, monkeypatch):
    monkeypatch.delenv('NAO_WALK_SHARE', raising=False)
    assert resources.share_root() == repo_root
    assert resources.urdf_path() == repo_root / 'urdf' / 'nao_v33.urdf'
    assert resources.config_path('robot') == repo_root / 'config' / 'robot.yaml'
    assert resources.config_path('robot.yaml') == resources.config_path('robot')
    cfg = resources.load_config('robot')
    assert cfg['fsr']['range_n'] == [0.0, 25.0]
    assert len(cfg['fsr']['cells']) == 8
    assert cfg['timing']['dcm_cycle_s'] == 0.01


def test_nao_walk_share_overrides(repo_root, tmp_path, monkeypatch):
    (tmp_path / 'urdf').mkdir()
    (tmp_path / 'config').mkdir()
    shutil.copy(repo_root / 'urdf' / 'nao_v33.urdf', tmp_path / 'urdf' / 'nao_v33.urdf')
    (tmp_path / 'config' / 'robot.yaml').write_text('fsr: {range_n: [0, 1]}\n')
    monkeypatch.setenv('NAO_WALK_SHARE', str(tmp_path))
    assert resources.share_root() == tmp_path
    assert resources.urdf_path() == tmp_path / 'urdf' / 'nao_v33.urdf'
    assert resources.load_config('robot') == {'fsr': {'range_n': [0, 1]}}
    assert RobotModel.load().total_mass == pytest.approx(5.00591, abs=1e-9)
    (tmp_path / 'config' / 'empty.yaml').write_text('')
    assert resources.load_config('empty') == {}
    with pytest.raises(resources.ResourceNotFoundError):
        resources.config_path('missing')
    with pytest.raises(resources.ResourceNotFoundError):
        resources.urdf_path('other.urdf')


def test_incomplete_share_falls_back_to_source(repo_root, tmp_path, monkeypatch):
    (tmp_path / 'urdf').mkdir()                  # no config/: not a valid share root
    monkeypatch.setenv('NAO_WALK_SHARE', str(tmp_path))
    assert resources.share_root() == repo_root
    assert issubclass(resources.ResourceNotFoundError, FileNotFoundError)
