"""The order in which the bench hands its jobs to workers: the long coffee units first."""

from ktdsl.bench.faults_bench import fault_jobs
from ktdsl.bench.runner import merge
from ktdsl.bench.trials import EXPERIMENTS, heaviest_first, jobs_for


def test_coffee_units_go_first_and_each_weight_keeps_trial_order():
    planned = jobs_for(3, 0, frozenset(EXPERIMENTS))
    ordered = heaviest_first(planned)
    assert [(job.unit, job.trial) for job in ordered] == [
        ("coffee", 0), ("coffee", 1), ("coffee", 2),
        ("pour", 0), ("tea_fresh", 0), ("pour", 1), ("tea_fresh", 1), ("pour", 2), ("tea_fresh", 2),
    ]
    assert sorted(ordered, key=planned.index) == planned


def test_the_tables_follow_the_plan_whatever_order_the_jobs_ran_in():
    planned = jobs_for(2, 0, frozenset({"pouring", "coffee"}))
    done = {job: {"pouring" if job.unit == "pour" else "coffee": {"trial": job.trial}}
            for job in reversed(heaviest_first(planned))}
    assert merge(planned, done) == {"pouring": [{"trial": 0}, {"trial": 1}],
                                    "coffee": [{"trial": 0}, {"trial": 1}]}


def test_the_fault_bench_is_ordered_the_same_way():
    ordered = heaviest_first(fault_jobs(2, 0))
    units = [job.unit for job in ordered]
    assert units == sorted(units, key=lambda unit: unit != "coffee")
