"""The closures of the 2D TDGL (16)-(17) against the linearised hydrodynamics, mode by mode.

For each sheared-frame Fourier mode of the independent reference (tests/references/sheared_mode_table.json:
the linearised Eqs. (1)-(6) started on the least stable eigenvector, integrated in extended precision,
written from the paper alone), ln(|A(tau)|/|A(0)|) from the linear part of Eq. (16) with the adiabatic
closure and with the H1-H3 closure (A the envelope of e^{i q_c zeta}: the hydrodynamic mode (q_xi, q_zeta)
is the TDGL mode (q_xi, q_zeta - q_c)), and the difference closure - reference.
"""

from __future__ import annotations

import json

from shearband.solver import closure_query, linear_theory

from . import artefact

REFERENCE = artefact.ROOT / "tests" / "references" / "sheared_mode_table.json"
INPUTS = ("studies/closure_check.py", "solver/closure.py", "solver/closure_query.py", "generated/closure.py",
          "generated/hybrid.py", "generated/hybrid.json", "tests/references/sheared_mode_table.json")  # fmt: skip
CLOSURES = ("adiabatic", "hybrid-H1-H3")


def document() -> dict[str, object]:
    """Every case of the reference table with both closures' ln ratios and errors."""
    ref = json.loads(REFERENCE.read_text())
    eps, theta0 = float(ref["eps"]), float(ref["theta0"])
    rows = []
    for case in ref["cases"]:
        nu0 = float(case["nu0"])
        lin = linear_theory.coefficient_row(nu0, theta0)
        K_xi, K_zeta = case["q_xi_value"], case["q_zeta_value"] - lin["q_c"]
        row = {"nu0": nu0, "q_xi": case["q_xi"], "q_zeta": case["q_zeta"], "tau": case["tau"],
               "reference": case["ln_ratio"], "converged_digits": case["converged_digits"]}  # fmt: skip
        for name in CLOSURES:
            c = closure_query.make_closure(name, nu0, theta0, eps, lin["q_c"])
            got = closure_query.ln_ratio(c, lin["sigma_c"], lin["D"], K_xi, K_zeta, case["tau"])
            row[name] = got
            row[f"{name}_error"] = [g - r for g, r in zip(got, case["ln_ratio"], strict=True)]
        rows.append(row)
    return {"description": (__doc__ or "").strip(), "eps": eps, "theta0": theta0, "cases": rows}


def main() -> None:
    artefact.write_json(artefact.RESULTS / "closure_check.json", document(), "shearband.studies.closure_check",
                        INPUTS)  # fmt: skip


if __name__ == "__main__":
    main()
