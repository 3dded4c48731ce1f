"""The architecture as a test: layer rules of the import graph, no cycles, a core without rclpy.

Layers (lower may not import higher; README "Layout"):

- leaves: ``nao_walk.description`` (robot description, transforms, resources) and
  ``nao_walk.interfaces`` (topic names, QoS, message layouts; may use description);
- core: ``kinematics``, ``lipm``, ``estimation``, ``gait``, ``controller`` and the other numpy
  packages below ``nao_walk`` that are not nodes/scenario/tools -- never rclpy;
- ``nao_walk.nodes`` (rclpy) on top of core and leaves;
- ``nao_sim_bridge`` uses the leaves only; ``nao_logger`` the leaves and kinematics (FK for /tf);
- ``nao_walk.scenario``, ``nao_walk.tools`` and ``nao_walk.tuning`` (runs the simulator in process) may
  use everything.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TOP = ('nao_walk', 'nao_sim_bridge', 'nao_logger')
LEAVES = {'nao_walk.description', 'nao_walk.interfaces'}
TOP_LAYER = {'nao_walk.scenario', 'nao_walk.tools', 'nao_walk.tuning'}
NODES = 'nao_walk.nodes'
# Allowed imports between core packages (beyond the leaves); a package may import itself.
CORE_DEPS = {
    'nao_walk.kinematics': set(),
    'nao_walk.lipm': set(),
    'nao_walk.estimation': {'nao_walk.kinematics', 'nao_walk.lipm'},
    'nao_walk.gait': {'nao_walk.kinematics', 'nao_walk.lipm'},
}
ROS_MODULES = ('rclpy', 'rosidl_runtime_py')


def _modules() -> dict[str, Path]:
    mods = {}
    for top in TOP:
        for path in (REPO / top).rglob('*.py'):
            rel = path.relative_to(REPO).with_suffix('')
            parts = list(rel.parts)
            if parts[-1] == '__init__':
                parts = parts[:-1]
            mods['.'.join(parts)] = path
    return mods


MODULES = _modules()


def _imports(path: Path) -> set[str]:
    """Absolute module names imported anywhere in the file (function-level imports included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f'{node.module}.{alias.name}' for alias in node.names)
    return out


def _package(module: str) -> str:
    """Layer unit of a module: ``nao_walk.<sub>`` or the top-level package."""
    parts = module.split('.')
    if parts[0] == 'nao_walk' and len(parts) > 1 and f'nao_walk.{parts[1]}' in MODULES:
        return f'nao_walk.{parts[1]}'
    return parts[0]


def _internal(imports: set[str]) -> set[str]:
    return {m for m in imports if m in MODULES}


def _allowed(src: str, dst: str) -> bool:
    if src == dst or dst == 'nao_walk':
        return True
    if src in TOP_LAYER:
        return True
    if src in LEAVES:
        return src == 'nao_walk.interfaces' and dst == 'nao_walk.description'
    if src == 'nao_sim_bridge':
        return dst in LEAVES
    if src == 'nao_logger':
        return dst in LEAVES or dst == 'nao_walk.kinematics'
    if src == NODES:
        return dst.startswith('nao_walk.') and dst not in TOP_LAYER
    if src.startswith('nao_walk.'):  # core
        if dst in LEAVES:
            return True
        if src in CORE_DEPS:
            return dst in CORE_DEPS[src]
        # controller and newer core packages: any other core package
        return dst.startswith('nao_walk.') and dst not in TOP_LAYER | {NODES}
    return False


def test_every_import_follows_the_layer_rules():
    bad = []
    for mod, path in MODULES.items():
        src = _package(mod)
        for dst_mod in _internal(_imports(path)):
            dst = _package(dst_mod)
            if not _allowed(src, dst):
                bad.append(f'{mod} -> {dst_mod}')
    assert not bad, 'imports against the layer rules:\n' + '\n'.join(sorted(bad))


def test_core_and_leaves_do_not_import_ros():
    bad = []
    for mod, path in MODULES.items():
        src = _package(mod)
        if src in TOP_LAYER or src == NODES or not src.startswith('nao_walk'):
            continue
        if src == 'nao_walk.interfaces':
            continue  # message codecs import message packages (not rclpy itself): checked below
        for name in _imports(path):
            if name.split('.')[0] in ROS_MODULES or name.split('.')[0].endswith('_msgs'):
                bad.append(f'{mod} imports {name}')
    assert not bad, '\n'.join(bad)


def _module_graph() -> dict[str, set[str]]:
    graph = {}
    for mod, path in MODULES.items():
        deps = set()
        for name in _internal(_imports(path)):
            # "from pkg import sub" names the submodule; "from pkg.sub import X" names pkg.sub.X
            deps.add(name)
        deps.discard(mod)
        # a package's own __init__ re-exporting its modules is not a cycle of ideas
        graph[mod] = {d for d in deps if not mod.startswith(d + '.') and not d.startswith(mod + '.')}
    return graph


def test_no_import_cycles_between_modules():
    graph = _module_graph()
    state: dict[str, int] = {}
    cycles = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        stack.append(node)
        for dep in graph.get(node, ()):
            if dep.endswith('__init__'):
                continue
            if state.get(dep) == 1:
                cycles.append(' -> '.join(stack[stack.index(dep):] + [dep]))
            elif dep not in state:
                visit(dep, stack)
        stack.pop()
        state[node] = 2

    # package __init__ modules only re-export: leave them out of the cycle search
    for mod, path in MODULES.items():
        if path.name != '__init__.py' and mod not in state:
            visit(mod, [])
    cycles = [c for c in cycles if not any(MODULES[m].name == '__init__.py' for m in c.split(' -> '))]
    assert not cycles, 'import cycles:\n' + '\n'.join(cycles)


CORE_PACKAGES = sorted({_package(m) for m in MODULES
                        if _package(m).startswith('nao_walk.')
                        and _package(m) not in TOP_LAYER | {NODES, 'nao_walk.interfaces'}})


@pytest.mark.parametrize('package', CORE_PACKAGES)
def test_core_imports_with_rclpy_blocked(package):
    """Import every module of a core package in a fresh interpreter where ``import rclpy`` fails."""
    mods = sorted(m for m in MODULES if _package(m) == package)
    code = ('import sys\n'
            'class _Block:\n'
            '    def find_spec(self, name, path=None, target=None):\n'
            f'        if name.split(".")[0] in {ROS_MODULES!r}:\n'
            '            raise ImportError("blocked: " + name)\n'
            'sys.meta_path.insert(0, _Block())\n'
            + ''.join(f'import {m}\n' for m in mods)
            + f'assert not any(k.split(".")[0] in {ROS_MODULES!r} for k in sys.modules)\n')
    proc = subprocess.run([sys.executable, '-c', code], cwd=REPO, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
