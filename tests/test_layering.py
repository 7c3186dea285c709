"""The layering the architecture promises (docs/architecture.md), checked on the sources.

* ndo-core depends on nothing of the project: not on the simulator, not on the binding.
* ndo-sim depends on ndo-core only.
* The binding (crates/ndo-py) holds no model logic: no transcendental functions or matrix
  factorizations, which is where equations would show. It converts, dispatches and maps errors.
"""

import re
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parent.parent
CRATES = ROOT / "crates"


def dependencies(crate: str) -> set[str]:
    manifest = tomllib.loads((CRATES / crate / "Cargo.toml").read_text(encoding="utf-8"))
    names = set(manifest.get("dependencies", {}))
    for target in manifest.get("target", {}).values():
        names |= set(target.get("dependencies", {}))
    return names


def sources(crate: str) -> list[Path]:
    return sorted((CRATES / crate / "src").rglob("*.rs"))


def test_core_depends_on_nothing_of_the_project():
    assert not {"ndo-sim", "ndo-py", "ndo-alloc-count"} & dependencies("ndo-core")
    for path in sources("ndo-core"):
        code = path.read_text(encoding="utf-8")
        assert "ndo_sim" not in re.sub(r"//.*", "", code), path


def test_simulator_depends_on_the_core_only():
    project = {d for d in dependencies("ndo-sim") if d.startswith("ndo")}
    assert project == {"ndo-core"}


MATH = re.compile(
    r"\.(sin|cos|tan|asin|acos|atan2?|exp|exp_m1|ln|log10|sqrt|powi|powf|sin_cos|"
    r"cholesky|lu|qr|symmetric_eigen|try_inverse|determinant)\("
)


def test_binding_holds_no_model_logic():
    found = []
    for path in sources("ndo-py"):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("//", 1)[0]
            if MATH.search(code):
                found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not found, found


def test_the_math_pattern_has_teeth():
    assert MATH.search("let r = (-rate * t).exp();")
    assert MATH.search("m.cholesky()")
    assert not MATH.search("let expected = shape;")
