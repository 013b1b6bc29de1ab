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


def test_a_refused_re_use_teaching_is_a_failed_tea_trial_not_an_aborted_bench(monkeypatch, tmp_path):
    from pathlib import Path

    from ktdsl.bench import trials
    from ktdsl.robot.judging.success import Verdict
    from ktdsl.robot.manager.execution import TeachingRefused, TeachingRound

    missed = Verdict("inside(tea, cup)", "tea", False, 0.298, "not inside (the tea's centre is 29.8 cm away)")
    taught = TeachingRound(12.0, 41.5, ("tea",), (missed,))

    def refuse(path: Path, job: trials.Job, **options):
        raise TeachingRefused(path, taught)

    monkeypatch.setattr(trials, "_run", refuse)
    job = trials.Job(trial=2, unit="coffee", seed=0, experiments=frozenset({"tea"}))
    reuse = trials._tea_reuse(job, tmp_path / "tea.kt")
    assert reuse["total_s"] == 29.5 and reuse["run"]["success"] is False
    assert reuse["run"]["verdicts"] == {"inside(tea, cup)": False} and "29.8 cm" in reuse["run"]["refused"]
    fresh = {"total_s": 80.0, "subtasks_s": {}, "segments": {"preparetea": 9}}
    tables = build_tables({"tea": [{"fresh": fresh, "reuse": reuse}]})
    assert tables["tea"].data["reuse_run_success"] == 0.0
