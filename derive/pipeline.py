"""The one entry point of the derivation (`make derive` = `python -m shearband.derive`).

Stages, in order, each a function of the one before:
  1. transport      Table 1, Eq. (7)                         (transport.py)
  2. hydrodynamics  Eqs. (1)-(6) in jet symbols              (hydrodynamics.py)
  3. homogeneous    phi_0 and its energy balance             (homogeneous.py)
  4. linear         L(k, eps), long-wave orders, slow modes  (linear.py)
  5. multiscale     the amplitude expansion, c3 and c5       (multiscale.py)
  6. coefficients   q_c, sigma_c, D-bar, c3, c5              (coefficients.py)
  7. emit           generated/model.py (numeric_model.py), generated/*.json (emit.py)
  8. hybrid         D-bar_1(tau), D-bar_2(tau) of Eq. (16)    (hybrid.py: hybrid.json, hybrid.py)
  9. report         generated/derivation.md, *.svg           (report.py)
 10. codegen        generated/tdgl_kernels*.pyx              (codegen.py)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from . import coefficients, emit, hybrid, numeric_model, report

GENERATED = Path(__file__).resolve().parent.parent / "generated"


def main(out: Path = GENERATED) -> None:
    """Regenerate everything in generated/ from the derivation, reporting each stage's time."""
    t0 = time.perf_counter()

    def stage(name: str) -> None:
        print(f"[derive] {name:<28s} {time.perf_counter() - t0:7.1f} s", file=sys.stderr)

    (out / "model.py").write_text(numeric_model.source())
    stage("generated/model.py")
    doc = coefficients.coefficients_document()
    emit.write_json(out / "coefficients.json", doc)
    stage("generated/coefficients.json")
    q_c = {v: row["q_c"] for v, row in zip(coefficients.NU_TABLE, doc["table"], strict=True)}
    emit.write_json(out / "hybrid.json", hybrid.hybrid_document(coefficients.NU_TABLE, q_c), emit.HYBRID_INPUTS)
    (out / "hybrid.py").write_text(hybrid.source())
    stage("generated/hybrid.json, hybrid.py")
    emit.write_json(out / "linear_survey.json", coefficients.linear_survey())
    stage("generated/linear_survey.json")
    report.write(out)
    stage("generated/derivation.md")
    from . import codegen  # the fused RK4 kernels of Eqs. (16)-(20)

    stage(", ".join(f"generated/{p.name}" for p in codegen.write(out)))
