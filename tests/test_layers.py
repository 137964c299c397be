"""The packages import one way, downward through these layers (every import, also those inside a
function): a module may import its own layer and the layers below it, never one above."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("abs_hil", "plant_node", "controller_node", "actuator_node")

# Lowest first. A module belongs to the layer of its longest matching prefix: the prefix itself and
# the modules under it, except for a name in ONLY_ITSELF, which holds that one module alone. The
# package abs_hil is such a name: its modules are placed one by one, so a new one is in no layer
# (and fails the test below) until it is given one.
ONLY_ITSELF = frozenset({"abs_hil"})
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("abs_hil", "abs_hil.params", "abs_hil.console", "abs_hil.exit_status", "abs_hil.lazy_asammdf")),
    ("models", ("plant_node", "controller_node", "actuator_node")),
    ("config", ("abs_hil.config",)),
    ("bus", ("abs_hil.bus",)),
    ("node", ("abs_hil.node",)),
    ("node processes", ("plant_node.__main__", "controller_node.__main__", "actuator_node.__main__")),
    ("analysis", ("abs_hil.analysis",)),
    ("rig", ("abs_hil.rig",)),
    ("campaign", ("abs_hil.campaign",)),
    ("bench", ("abs_hil.bench",)),
    ("cli", ("abs_hil.cli", "abs_hil.__main__", "abs_hil.generated_docs")),
)


def layer_of(module: str) -> int:
    best, rank = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            under = p not in ONLY_ITSELF and module.startswith(p + ".")
            if (module == p or under) and len(p) > best:
                best, rank = len(p), i
    if rank is None:
        raise AssertionError(f"{module} is in no layer")
    return rank


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(dotted: str) -> bool:
    where = ROOT / Path(*dotted.split("."))
    return where.with_suffix(".py").is_file() or (where / "__init__.py").is_file()


def imports_in(source: str, package: str) -> list[tuple[int, str]]:
    """(line, module) of every first-party import in `source`, a module of `package`; relative
    imports resolved, and `from abs_hil.bus import codec` read as the module abs_hil.bus.codec."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = node.module or ""
            if node.level:
                parts = package.split(".")
                target = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            out += [(node.lineno, f"{target}.{a.name}" if _is_module(f"{target}.{a.name}") else target)
                    for a in node.names]
    return [(ln, m) for ln, m in out if m.split(".")[0] in PACKAGES]


def imports_of(path: Path) -> list[tuple[int, str]]:
    name = module_name(path)
    return imports_in(path.read_text(), name if path.name == "__init__.py" else name.rpartition(".")[0])


SOURCES = sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def _has_a_layer(module: str) -> bool:
    try:
        layer_of(module)
    except AssertionError:
        return False
    return True


def test_every_module_is_in_a_layer():
    assert SOURCES
    unplaced = [module_name(p) for p in SOURCES if not _has_a_layer(module_name(p))]
    assert not unplaced, "in no layer (add them to LAYERS): " + ", ".join(unplaced)


def test_a_module_not_listed_is_in_no_layer():
    """abs_hil's own modules are listed one by one: the package's name does not cover them."""
    assert layer_of("abs_hil") == layer_of("abs_hil.console") == 0
    assert layer_of("abs_hil.bus.codec") == layer_of("abs_hil.bus")
    assert layer_of("plant_node.dynamics") == layer_of("plant_node")
    for module in ("abs_hil.stray", "abs_hil.newpkg", "abs_hil.newpkg.part", "abs_hil_other"):
        assert not _has_a_layer(module), module


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_imports_a_layer_above_its_own(path):
    me = module_name(path)
    mine = layer_of(me)
    upward = [f"line {ln}: {target} ({LAYERS[layer_of(target)][0]})" for ln, target in imports_of(path)
              if layer_of(target) > mine]
    assert not upward, f"{me} ({LAYERS[mine][0]}) imports upward: " + "; ".join(upward)


def test_the_check_sees_an_upward_import():
    """The checker itself: an import inside a function, a relative one and a module imported by
    `from package import module` are all seen, and each lands in its layer."""
    source = ("from . import dynamics\n"
              "def f():\n"
              "    from abs_hil.rig import sim\n"
              "    from abs_hil.node.link import NodeLink\n")
    found = imports_in(source, "plant_node")
    assert [m for _, m in found] == ["plant_node.dynamics", "abs_hil.rig.sim", "abs_hil.node.link"]
    mine = layer_of("plant_node.plant")
    assert [layer_of(m) > mine for _, m in found] == [False, True, True]
    assert layer_of("plant_node.__main__") > layer_of("abs_hil.node.link") > layer_of("plant_node.plant")
    assert layer_of("abs_hil.cli.run") == len(LAYERS) - 1


def test_the_node_processes_do_not_import_numpy():
    """numpy is 1.3 s of a node's 3.3 s of imports in the UML guest, at every rig launch
    (docs/testing.md): a node process imports it only where a table, an array or the engine is used."""
    import subprocess
    import sys
    code = ("import sys; import abs_hil.lazy_asammdf as la; la.defer(); "
            "import plant_node.__main__, controller_node.__main__, actuator_node.__main__; "
            "print(sorted(m for m in sys.modules if m == 'numpy' or m.startswith('numpy.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         cwd=Path(__file__).resolve().parents[1])
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
