"""The bench's tables from given measurements: what each row and check reports (no simulation)."""

from ktdsl.bench.tables import build_tables


def coop_trial(alone: float, together: float, switch: float | None, success: bool = True) -> dict:
    return {"alone": {"total_s": alone, "success": True}, "run": {"total_s": together, "success": success},
            "switch_s": switch}


def test_cooperative_table_reports_the_ratio_and_the_switch_delay():
    tables = build_tables({"cooperative": [coop_trial(120.0, 90.0, 0.8), coop_trial(110.0, 80.0, 1.4),
                                           coop_trial(100.0, 70.0, None, success=False)]})
    data = tables["cooperative"].data
    assert data["cooperative_over_alone"] == round(80.0 / 110.0, 3)
    assert data["switch_s"] == {"mean": 1.1, "std": 0.424, "n": 2}
    assert data["switched_within_1s"] == 1
    assert data["success"] == round(2 / 3, 3)
    checks = {c["what"]: c for c in tables["summary"].data["checks"]}
    assert checks["cooperative: switched within 1 s of the lift"]["met"] is False
    assert checks["cooperative / alone"]["met"] is False
    assert "switch to add(coffee) after the lift" in tables["cooperative"].markdown()
