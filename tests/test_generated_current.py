"""generated/ is what the current derivation writes: fingerprints (fast) and byte-for-byte rebuilds."""

import json
from pathlib import Path

import pytest

from shearband.derive import coefficients, emit, pipeline

GENERATED = Path(pipeline.GENERATED)


def test_every_generated_file_carries_the_fingerprint_of_the_current_derive_sources():
    digest = emit.inputs_digest()
    for path in sorted(GENERATED.glob("*.py")) + sorted(GENERATED.glob("*.pyx")):
        if path.name == "__init__.py":
            continue
        assert f"sha256 {digest}" in path.read_text(), f"{path.name} is stale: run `make derive`"
    for path in sorted(GENERATED.glob("*.json")):
        assert json.loads(path.read_text())["provenance"]["inputs_sha256"] == digest, f"{path.name} is stale"


def test_fingerprint_changes_when_a_derive_source_changes(tmp_path, monkeypatch):
    for src in emit.DERIVE.glob("*.py"):
        (tmp_path / src.name).write_bytes(src.read_bytes())
    monkeypatch.setattr(emit, "DERIVE", tmp_path)
    before = emit.inputs_digest()
    (tmp_path / "linear.py").write_text((tmp_path / "linear.py").read_text() + "\n# changed\n")
    assert emit.inputs_digest() != before


def test_model_module_is_rebuilt_byte_for_byte():
    assert pipeline.model_module() == (GENERATED / "model.py").read_text()


@pytest.mark.parametrize("index", [0, 30, 42, 80])
def test_coefficient_rows_are_rebuilt_exactly(index):
    committed = json.loads((GENERATED / "coefficients.json").read_text())["table"][index]
    assert coefficients.row(coefficients.NU_TABLE[index]) == committed
