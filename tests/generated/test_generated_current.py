"""generated/ is what the current derivation writes: fingerprints (fast) and byte-for-byte rebuilds."""

import json
import re
from pathlib import Path

import pytest

from shearband.derive import coefficients, emit, numeric_model, pipeline

GENERATED = Path(pipeline.GENERATED)


def _declared(label: str) -> tuple[str, ...] | None:
    """The inputs a stamp declares: None for all of derive/*.py, else the listed file names."""
    if label == "derive/*.py":
        return None
    return tuple(name.removeprefix("derive/") for name in label.split())  # other folders stay repo-relative


def test_every_generated_file_carries_the_fingerprint_of_the_current_derive_sources():
    stamped = [p for p in sorted(GENERATED.iterdir()) if p.suffix in (".py", ".pyx", ".md") and p.name != "__init__.py"]
    assert stamped
    for path in stamped:
        match = re.search(r"Inputs: (.+?), sha256 ([0-9a-f]{64})", path.read_text())
        assert match, f"{path.name} carries no generator stamp"
        assert emit.inputs_digest(_declared(match[1])) == match[2], f"{path.name} is stale: run `make derive`"
    for path in sorted(GENERATED.glob("*.json")):
        stamp = json.loads(path.read_text())["provenance"]
        assert emit.inputs_digest(_declared(stamp["inputs"])) == stamp["inputs_sha256"], f"{path.name} is stale"


def test_fingerprint_changes_when_a_derive_source_changes(tmp_path, monkeypatch):
    for src in emit.DERIVE.glob("*.py"):
        (tmp_path / src.name).write_bytes(src.read_bytes())
    monkeypatch.setattr(emit, "DERIVE", tmp_path)
    before = emit.inputs_digest()
    (tmp_path / "linear.py").write_text((tmp_path / "linear.py").read_text() + "\n# changed\n")
    assert emit.inputs_digest() != before


def test_model_module_is_rebuilt_byte_for_byte():
    assert numeric_model.source() == (GENERATED / "model.py").read_text()


@pytest.mark.parametrize("index", [0, 30, 42, 80])
def test_coefficient_rows_are_rebuilt_exactly(index):
    committed = json.loads((GENERATED / "coefficients.json").read_text())["table"][index]
    assert coefficients.row(coefficients.NU_TABLE[index]) == committed
