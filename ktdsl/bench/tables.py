"""Per-experiment tables from trial measurements: ours beside the paper's, as markdown and JSON."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ktdsl.bench import paper_figures as paper
from ktdsl.bench.paper_figures import Figure, SubtaskFigures

TARGET_SUCCESS = 0.95
TARGET_EXEC_OVER_TEACH = 1.0
TARGET_COOP_OVER_ALONE = 0.7
TARGET_REUSE_REDUCTION = 0.5


@dataclass(frozen=True)
class Stat:
    """Mean ± sample std of one quantity over the trials that measured it."""

    mean: float
    std: float
    n: int

    @classmethod
    def of(cls, values: Sequence[float]) -> Stat | None:
        if not values:
            return None
        array = np.asarray(values, dtype=float)
        return cls(float(array.mean()), float(array.std(ddof=1)) if len(array) > 1 else 0.0, len(array))

    def text(self) -> str:
        return f"{self.mean:.1f} ± {self.std:.1f}"

    def to_json(self) -> dict:
        return {"mean": round(self.mean, 3), "std": round(self.std, 3), "n": self.n}


@dataclass(frozen=True)
class Table:
    """One printed table; ``data`` holds the same figures as numbers."""

    name: str
    """File stem under ``--out``."""
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    data: dict
    notes: tuple[str, ...] = field(default=())

    def markdown(self) -> str:
        lines = [f"### {self.title}", "", "| " + " | ".join(self.columns) + " |",
                 "|" + "|".join(" --- " for _ in self.columns) + "|"]
        lines += ["| " + " | ".join(row) + " |" for row in self.rows]
        lines += [""] + [f"- {note}" for note in self.notes]
        return "\n".join(lines).rstrip() + "\n"

    def to_json(self) -> dict:
        return {"name": self.name, "title": self.title, **self.data}


def _figure(stat: Stat | None) -> str:
    return "—" if stat is None else stat.text()


def _paper(figure: Figure | None) -> str:
    return "—" if figure is None else f"{figure.mean:.1f} ± {figure.std:.1f}"


def _ratio(ours: float | None, theirs: float | None) -> float | None:
    return None if ours is None or not theirs else ours / theirs


def _num(value: float | None, digits: int = 2) -> str:
    return "—" if value is None else f"{value:.{digits}f}"


def _rate(flags: Sequence[bool]) -> float | None:
    return sum(flags) / len(flags) if flags else None


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 3)


def _stat_json(stat: Stat | None) -> dict | None:
    return None if stat is None else stat.to_json()


def task_table(name: str, title: str, task: str, figures: Mapping[str, SubtaskFigures],
               trials: Sequence[Mapping]) -> Table:
    """Teaching and execution per subtask and for the whole ``task`` (the last row), beside ``figures``."""
    names = [n for n in figures if n != task]
    seen = {n for t in trials for n in (*t["teach"]["subtasks_s"], *t["run"]["subtasks_s"]) if n != task}
    names += sorted(seen - set(names))
    rows, data = [], []
    for subtask in [*names, task]:
        whole = subtask == task
        teach = Stat.of([t["teach"]["total_s"] if whole else t["teach"]["subtasks_s"][subtask]
                         for t in trials if whole or subtask in t["teach"]["subtasks_s"]])
        run = Stat.of([t["run"]["total_s"] if whole else t["run"]["subtasks_s"][subtask]
                       for t in trials if whole or subtask in t["run"]["subtasks_s"]])
        success = _rate([t["run"]["success"] if whole else t["run"]["subtask_success"].get(subtask, False)
                         for t in trials])
        segments = Stat.of([t["teach"]["segments"].get(subtask, 0) for t in trials])
        theirs = figures.get(subtask, SubtaskFigures(None, None, None))
        teach_ratio = _ratio(teach and teach.mean, theirs.teaching and theirs.teaching.mean)
        run_ratio = _ratio(run and run.mean, theirs.execution and theirs.execution.mean)
        exec_over_teach = _ratio(run and run.mean, teach and teach.mean)
        rows.append((subtask, _num(segments and segments.mean, 1), _figure(teach), _paper(theirs.teaching),
                     _num(teach_ratio), _figure(run), _paper(theirs.execution), _num(run_ratio),
                     _num(exec_over_teach), _num(success), _num(theirs.success, 1)))
        data.append({
            "subtask": subtask, "segments": _stat_json(segments), "teaching_s": _stat_json(teach),
            "paper_teaching_s": theirs.teaching and theirs.teaching._asdict(), "teaching_ratio": _round(teach_ratio),
            "execution_s": _stat_json(run), "paper_execution_s": theirs.execution and theirs.execution._asdict(),
            "execution_ratio": _round(run_ratio), "execution_over_teaching": _round(exec_over_teach),
            "success": _round(success), "paper_success": theirs.success,
        })
    columns = ("subtask", "segments", "teach s", "paper", "ratio", "exec s", "paper", "ratio", "exec/teach",
               "success", "paper")
    notes = ("sim seconds; ratio = ours / paper; segments = primitives learned for the subtask (mean);",
             "success is judged physically per trial (the task row: every `expect` passed).")
    return Table(name, title, columns, tuple(rows), {"trials": len(trials), "rows": data}, notes)


def cooperative_table(trials: Sequence[Mapping]) -> Table:
    alone = Stat.of([t["alone"]["total_s"] for t in trials])
    coop = Stat.of([t["run"]["total_s"] for t in trials])
    ratio = _ratio(coop and coop.mean, alone and alone.mean)
    paper_alone = paper.COFFEE["preparecoffee"].execution
    paper_ratio = paper.COOPERATIVE.mean / paper_alone.mean
    success = _rate([t["run"]["success"] for t in trials])
    switches = [t.get("switch_s") for t in trials]
    switch = Stat.of([s for s in switches if s is not None])
    rows = (
        ("robot alone", _figure(alone), _paper(paper_alone), _num(_ratio(alone and alone.mean, paper_alone.mean)),
         _num(_rate([t["alone"]["success"] for t in trials]))),
        ("person adds the water", _figure(coop), _paper(paper.COOPERATIVE),
         _num(_ratio(coop and coop.mean, paper.COOPERATIVE.mean)), _num(success)),
        ("cooperative / alone", _num(ratio), _num(paper_ratio), _num(_ratio(ratio, paper_ratio)), ""),
        ("switch to add(coffee) after the lift, s", _figure(switch), "", "",
         f"{sum(s is not None and s <= 1.0 for s in switches)}/{len(switches)} within 1 s"),
    )
    data = {"trials": len(trials), "alone_s": _stat_json(alone), "cooperative_s": _stat_json(coop),
            "paper_alone_s": paper_alone._asdict(), "paper_cooperative_s": paper.COOPERATIVE._asdict(),
            "cooperative_over_alone": _round(ratio), "paper_cooperative_over_alone": round(paper_ratio, 3),
            "success": _round(success), "switch_s": _stat_json(switch),
            "switched_within_1s": sum(s is not None and s <= 1.0 for s in switches)}
    notes = ("same execution seeds (placements) for both runs; scenarios/coop_water.scn lifts the bottle at about 4 s.",
             "switch: from the bottle rising 1 cm to the robot's first add(coffee) motion.")
    return Table("cooperative", "Cooperative coffee (Sect. 5.3): execution time, sim s",
                 ("run", "exec s", "paper", "ratio", "success"), rows, data, notes)


def closed_bottle_table(trials: Sequence[Mapping]) -> Table:
    first = Stat.of([t["first_pour"] for t in trials])
    run = Stat.of([t["run"]["total_s"] for t in trials])
    repeat_ok = _rate([t["run"]["success"] for t in trials])
    unchanged = _rate([t["file_unchanged"] for t in trials])
    success = _rate([t["success"] for t in trials])
    rows = ((f"{first.mean:.3f} ± {first.std:.3f}" if first else "—", _num(repeat_ok), _num(unchanged),
             _figure(run), _num(success), "shown (Fig. 11), not measured"),)
    data = {"trials": len(trials), "first_pour_fraction": _stat_json(first), "repeat_success": _round(repeat_ok),
            "file_unchanged": _round(unchanged), "execution_s": _stat_json(run), "success": _round(success)}
    notes = ("first pour: fraction of the water in the cup after a whole run with the cap on and nobody "
             "intervening; success = nothing poured then, the run with stop/uncap/repeat succeeds, and the "
             "learned task file is byte-identical afterwards.",
             "the scenario's `at 45.0 say stop` comes after `kt run` has already ended (the capped attempt "
             "looks done to the supervisor at ~34 s), so the stop is moved into the attempt's pour(water) "
             f"(mean {_figure(Stat.of([t['stop_s'] for t in trials]))} s).")
    return Table("closed_bottle", "Closed bottle (Sect. 5.3, Fig. 11): stop, uncap, repeat",
                 ("first pour in cup", "success after repeat", "file unchanged", "exec s", "success", "paper"),
                 rows, data, notes)


def tea_table(fresh: Sequence[Mapping], reuse: Sequence[Mapping]) -> Table:
    rows, data = [], {"trials": len(fresh)}
    for subtask, theirs in paper.TEA_FRESH.items():
        stat = Stat.of([t["total_s"] if subtask == "preparetea" else t["subtasks_s"][subtask]
                        for t in fresh if subtask == "preparetea" or subtask in t["subtasks_s"]])
        rows.append(("no", subtask, _figure(stat), _paper(theirs), _num(_ratio(stat and stat.mean, theirs.mean))))
        data[f"fresh_{subtask}_s"] = _stat_json(stat)
    reused = Stat.of([t["total_s"] for t in reuse])
    theirs = paper.TEA_REUSE["preparetea"]
    rows.append(("yes", "add(tea) = preparetea", _figure(reused), _paper(theirs),
                 _num(_ratio(reused and reused.mean, theirs.mean))))
    fresh_total = Stat.of([t["total_s"] for t in fresh])
    reduction = None if reused is None or fresh_total is None else 1.0 - reused.mean / fresh_total.mean
    rows.append(("", "teaching-time reduction", _num(reduction), _num(paper.REUSE_REDUCTION),
                 _num(_ratio(reduction, paper.REUSE_REDUCTION))))
    success = _rate([t["run"]["success"] for t in reuse])
    segments = Stat.of([t["segments"].get("preparetea", 0) for t in fresh])
    data.update({"reuse_preparetea_s": _stat_json(reused), "reduction": _round(reduction),
                 "paper_reduction": paper.REUSE_REDUCTION, "reuse_run_success": _round(success),
                 "fresh_segments": _stat_json(segments)})
    notes = ("re-use: add(water) was learned into tasks/lib/drinks.kt by teaching coffee; `run_task(tea.kt, "
             "demo=tea_reuse.demo)` pours by itself and is taught add(tea) when it asks for help.",
             f"no re-use: `teach_task(tea.kt, demo=tea.demo, reuse=False)`, {_num(segments and segments.mean, 1)} "
             "segments learned on average.",
             f"success of the re-use run, judged physically: {_num(success)}.")
    return Table("tea", "Prepare tea (Table 4): teaching time, sim s",
                 ("re-use", "subtask", "teach s", "paper", "ratio"), tuple(rows), data, notes)


def summary_table(tables: Mapping[str, Table]) -> Table:
    """The issue's targets, each with our figure and whether it is met."""
    checks: list[tuple[str, str, float | None, float | None, bool | None]] = []

    def check(what: str, target: str, ours: float | None, theirs: float | None, met: bool | None) -> None:
        checks.append((what, target, ours, theirs, met))

    for name, row_key in (("pouring", "add(water)"), ("coffee", "preparecoffee")):
        if name in tables:
            row = next(r for r in tables[name].data["rows"] if r["subtask"] == row_key)
            check(f"success, {name}", f">= {TARGET_SUCCESS}", row["success"], row["paper_success"],
                  row["success"] is not None and row["success"] >= TARGET_SUCCESS)
            ratio = row["execution_over_teaching"]
            theirs = row["paper_execution_s"]["mean"] / row["paper_teaching_s"]["mean"]
            check(f"exec / teach, {name}", f"<= {TARGET_EXEC_OVER_TEACH}", ratio, theirs,
                  ratio is not None and ratio <= TARGET_EXEC_OVER_TEACH)
    if "cooperative" in tables:
        data = tables["cooperative"].data
        check("success, cooperative", f">= {TARGET_SUCCESS}", data["success"], None,
              data["success"] is not None and data["success"] >= TARGET_SUCCESS)
        ratio = data["cooperative_over_alone"]
        check("cooperative / alone", f"<= {TARGET_COOP_OVER_ALONE}", ratio, data["paper_cooperative_over_alone"],
              ratio is not None and ratio <= TARGET_COOP_OVER_ALONE)
        within = data["switched_within_1s"] / data["trials"] if data["trials"] else None
        check("cooperative: switched within 1 s of the lift", "all trials", within, None,
              within is not None and within == 1.0)
    if "closed_bottle" in tables:
        rate = tables["closed_bottle"].data["success"]
        check("success, closed bottle", f">= {TARGET_SUCCESS}", rate, None,
              rate is not None and rate >= TARGET_SUCCESS)
    if "tea" in tables:
        data = tables["tea"].data
        check("success, tea with re-use", f">= {TARGET_SUCCESS}", data["reuse_run_success"], None,
              data["reuse_run_success"] is not None and data["reuse_run_success"] >= TARGET_SUCCESS)
        check("re-use teaching reduction", f">= {TARGET_REUSE_REDUCTION}", data["reduction"], paper.REUSE_REDUCTION,
              data["reduction"] is not None and data["reduction"] >= TARGET_REUSE_REDUCTION)
    rows = tuple((w, t, _num(o), _num(p), "yes" if m else "NO") for w, t, o, p, m in checks)
    data = {"checks": [{"what": w, "target": t, "ours": _round(o), "paper": None if p is None else round(p, 3),
                        "met": m} for w, t, o, p, m in checks]}
    return Table("summary", "Targets (issue 7)", ("what", "target", "ours", "paper", "met"), rows, data,
                 ("the DMP target is measured by `kt bench perf`.",))


def build_tables(results: Mapping[str, Sequence[Mapping]]) -> dict[str, Table]:
    """Tables for the experiments in ``results`` (experiment → per-trial measurements), then the summary."""
    tables: dict[str, Table] = {}
    if "pouring" in results:
        tables["pouring"] = task_table("pouring", "Pouring a drink (Table 2)", "add(water)", paper.POURING,
                                       results["pouring"])
    if "coffee" in results:
        tables["coffee"] = task_table("coffee", "Prepare coffee (Table 3)", "preparecoffee", paper.COFFEE,
                                      results["coffee"])
    if "cooperative" in results:
        tables["cooperative"] = cooperative_table(results["cooperative"])
    if "closed_bottle" in results:
        tables["closed_bottle"] = closed_bottle_table(results["closed_bottle"])
    if "tea" in results:
        trials = results["tea"]
        tables["tea"] = tea_table([t["fresh"] for t in trials], [t["reuse"] for t in trials])
    tables["summary"] = summary_table(tables)
    return tables
