"""The one entry point of the derivation: `python -m shearband.derive [generate | report]`.

`make derive` runs `generate` (stages 1-8 and 10), then the regime map (studies/regimes.py, which needs
the runtime evaluator of the coefficients and so cannot live here), then `report` (stage 9), which
reads every committed result it quotes.

Stages, in order, each a function of the one before:
  1. transport      Table 1, Eq. (7)                         (transport.py)
  2. hydrodynamics  Eqs. (1)-(6) in jet symbols              (hydrodynamics.py)
  3. homogeneous    phi_0 and its energy balance             (homogeneous.py)
  4. linear         L(k, eps), long-wave orders, slow modes  (linear.py)
  5. multiscale     the amplitude expansion, c3 and c5       (multiscale.py)
  6. coefficients   q_c, sigma_c, D-bar, c3, c5              (coefficients.py)
  7. emit           generated/model.py (numeric_model.py), generated/layering.py (layering_code.py),
                    generated/*.json (emit.py)
  8. closures       D-bar_1(tau), D-bar_2(tau) of Eq. (16): H1-H3 (hybrid.py: hybrid.json, hybrid.py) and
                    the adiabatic closure (closure.py: generated/closure.py)
  9. report         generated/derivation.md, *.svg           (report.py)
 10. codegen        generated/tdgl_kernels*.pyx              (codegen.py)
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from . import closure, coefficients, emit, hybrid, layering_code, numeric_model, report

GENERATED = Path(__file__).resolve().parent.parent / "generated"


def main(out: Path = GENERATED, stages: str = "all") -> None:
    """Regenerate generated/ from the derivation ("generate", "report" or "all"), reporting each stage's time."""
    if stages not in ("all", "generate", "report"):
        raise SystemExit(f"python -m shearband.derive: unknown stage {stages!r} (all, generate, report)")
    t0 = time.perf_counter()

    def stage(name: str) -> None:
        print(f"[derive] {name:<28s} {time.perf_counter() - t0:7.1f} s", file=sys.stderr)

    if stages in ("all", "generate"):
        (out / "model.py").write_text(numeric_model.source())
        stage("generated/model.py")
        (out / layering_code.OUTPUT).write_text(layering_code.source())
        stage("generated/layering.py")
        doc = coefficients.coefficients_document()
        emit.write_json(out / "coefficients.json", doc)
        stage("generated/coefficients.json")
        q_c = {v: row["q_c"] for v, row in zip(coefficients.NU_TABLE, doc["table"], strict=True)}
        emit.write_json(out / "hybrid.json", hybrid.hybrid_document(coefficients.NU_TABLE, q_c), emit.HYBRID_INPUTS)
        (out / "hybrid.py").write_text(hybrid.source())
        stage("generated/hybrid.json, hybrid.py")
        (out / "closure.py").write_text(closure.source())
        stage("generated/closure.py")
        emit.write_json(out / "linear_survey.json", coefficients.linear_survey())
        stage("generated/linear_survey.json")
        from . import codegen  # the fused RK4 kernels of Eqs. (16)-(20)

        stage(", ".join(f"generated/{p.name}" for p in codegen.write(out)))
    if stages in ("all", "report"):
        report.write(out)
        stage("generated/derivation.md")
