"""Find the package's runtime files (URDF, config) in every install layout.

Search order:
1. ``$NAO_WALK_SHARE`` if set (a directory holding ``urdf/`` and ``config/``);
2. the source tree next to this package (source checkout and ``pip install -e .``, where
   data_files are not installed);
3. ``<sys.prefix>/share/nao_walk`` (``pip install .`` into a venv);
4. the ament index (``colcon build`` + sourced workspace), if ``ament_index_python`` is importable.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import yaml

PACKAGE = 'nao_walk'
DEFAULT_URDF = 'nao_v33.urdf'


class ResourceNotFoundError(FileNotFoundError):
    """A runtime file of the package could not be located in any known layout."""


def _candidate_roots() -> list[Path]:
    roots: list[Path] = []
    env = os.environ.get('NAO_WALK_SHARE')
    if env:
        roots.append(Path(env))
    roots.append(Path(__file__).resolve().parents[2])  # nao_walk/description/ -> source tree
    roots.append(Path(sys.prefix) / 'share' / PACKAGE)
    try:
        from ament_index_python.packages import get_package_share_directory
        roots.append(Path(get_package_share_directory(PACKAGE)))
    except Exception:  # noqa: BLE001 - ament index absent or package not registered
        pass
    return roots


def share_root() -> Path:
    """Directory that holds ``urdf/`` and ``config/``."""
    for root in _candidate_roots():
        if (root / 'urdf').is_dir() and (root / 'config').is_dir():
            return root
    raise ResourceNotFoundError(
        'nao_walk runtime files not found; looked in: '
        + ', '.join(str(r) for r in _candidate_roots()) + ' (set NAO_WALK_SHARE)')


def urdf_path(name: str = DEFAULT_URDF) -> Path:
    """Path of a URDF file in ``urdf/``."""
    path = share_root() / 'urdf' / name
    if not path.is_file():
        raise ResourceNotFoundError(f'URDF {name!r} not found at {path}')
    return path


def config_path(name: str) -> Path:
    """Path of a YAML file in ``config/`` (``name`` with or without ``.yaml``)."""
    if not name.endswith('.yaml'):
        name += '.yaml'
    path = share_root() / 'config' / name
    if not path.is_file():
        raise ResourceNotFoundError(f'config {name!r} not found at {path}')
    return path


def load_config(name: str) -> dict:
    """Parsed YAML of ``config/<name>.yaml``."""
    with open(config_path(name), encoding='utf-8') as stream:
        data = yaml.safe_load(stream)
    return data if data is not None else {}
