"""Every committed study result carries the stamp of the files it was computed from, and the stamp is current."""

import json

import pytest

from shearband.studies import artefact

RESULTS = sorted(artefact.RESULTS.glob("*.json"))


def test_there_are_study_results():
    assert RESULTS


@pytest.mark.parametrize("path", RESULTS, ids=lambda p: p.stem)
def test_a_study_result_is_current_with_its_inputs(path):
    stamp = json.loads(path.read_text())["provenance"]
    assert stamp["generator"].startswith("shearband.studies.")
    assert artefact.is_current(path), f"{path.name} is stale: rerun {stamp['generator']} (make studies)"
