"""``kt bench faults``: every condition's fault lines parse, and the tables and summary from given outcomes."""

from __future__ import annotations

import numpy as np
import pytest

from ktdsl.bench.faults_bench import FAULTS, LEVELS, FaultJob, Moments, fault_jobs, fault_plan, fault_tables
from ktdsl.errors import KtError
from ktdsl.robot.people.fault_script import Slip, parse_faults
from ktdsl.robot.people.speech_input import parse_lines

MOMENTS = Moments("water", take_start=0.6, grasp=7.95, pour_end=33.9,
                  positions={"water": np.array([0.55, 0.10, 0.8]), "cup": np.array([0.60, -0.15, 0.8])})


@pytest.mark.parametrize("fault", FAULTS)
def test_every_condition_is_valid_fault_lines_timed_in_the_baseline(fault: str) -> None:
    for level in LEVELS:
        lines, speech = fault_plan(fault, level, MOMENTS)
        faults = parse_faults("\n".join(lines), fault)
        assert len(faults) == 1
        assert parse_lines(speech)[1] == []
    moderate, strong = (parse_faults("\n".join(fault_plan("slip", level, MOMENTS)[0]))[0].fault for level in LEVELS)
    assert moderate == Slip(8.55) and isinstance(strong, Slip) and strong.at > 15.0  # just lifted, then carried


def outcome(success: bool, sim_s: float, peak: float = 0.4, hung: bool = False) -> dict:
    return {"success": success, "sim_s": sim_s, "recovery_s": sim_s - 30.0 if success else None, "stalled": None,
            "hung": hung, "peak_torque_ratio": peak, "joint_margin_rad": 0.3, "exceeded": peak > 1.0}


def test_tables_and_summary_have_the_paper_bench_check_shape() -> None:
    planned = fault_jobs(2, 0, ("pour",))
    assert planned == [FaultJob(0, "pour", 0, "moderate"), FaultJob(0, "pour", 0, "strong"),
                       FaultJob(1, "pour", 0, "moderate"), FaultJob(1, "pour", 0, "strong")]
    assert [(j.unit, j.level) for j in fault_jobs(1, 0)] == [
        ("pour", "moderate"), ("coffee", "moderate"), ("pour", "strong"), ("coffee", "strong")]
    assert planned[2].run_seed == 1 and planned[2].teach_seed == 1001

    def conditions(level: str, failing: str | None = None) -> dict:
        return {f"{f}/{level}": outcome(f != failing, 34.0 if f != failing else 50.0, peak=0.4 if f != failing else 1.2)
                for f in FAULTS}

    done = {planned[0]: {"baseline": outcome(True, 30.0), "conditions": conditions("moderate")},
            planned[1]: {"baseline": outcome(True, 30.0), "conditions": conditions("strong")},
            planned[2]: {"baseline": outcome(True, 30.0), "conditions": conditions("moderate", failing="slip")},
            planned[3]: {"baseline": outcome(True, 30.0), "conditions": conditions("strong")}}
    tables = fault_tables(done, planned)
    assert set(tables) == {"pour", "summary"}
    rows = {r["fault"]: r for r in tables["pour"].data["rows"]}
    assert tables["pour"].data["trials"] == 2 and rows["none"]["runs"] == 2
    assert rows["slip/moderate"]["success"] == 0.5 and rows["push/strong"]["recovery_s"]["mean"] == 4.0
    checks = tables["summary"].to_json()["checks"]
    assert all(set(c) == {"what", "target", "ours", "met"} for c in checks)
    met = {c["what"]: c["met"] for c in checks}
    assert met["success, pour under slip/moderate"] is False and met["success, pour under push/moderate"] is True
    assert met["peak torque over its limit, every run"] is False
    assert met["runs that hung (reached the sim-time cap)"] is True
    assert "| slip/moderate | 0.50 |" in tables["pour"].markdown()


def test_unknown_tasks_and_levels_are_refused() -> None:
    with pytest.raises(KtError, match="unknown task"):
        fault_jobs(1, 0, ("tea",))
    with pytest.raises(KtError, match="unknown level"):
        fault_jobs(1, 0, levels=("mild",))
    assert [j.level for j in fault_jobs(2, 0, ("pour",), levels=("strong",))] == ["strong", "strong"]


def test_a_cached_job_is_read_back_not_run_again(tmp_path) -> None:
    from ktdsl.bench.faults_bench import run_fault_job

    job, _ = fault_jobs(1, 5, ("coffee",), cache=tmp_path)
    assert job.cached == tmp_path / "coffee-moderate-run5-teach1005.json"
    job.cached.write_text('{"baseline": {"success": true}, "conditions": {}}\n')
    assert run_fault_job(job) == {"baseline": {"success": True}, "conditions": {}}
