"""Importance weights on schema children: μ_b = w_b·(μ_parent + k·n_parent) + cue_b, and Eq. 2 with them."""

import pytest

from ktdsl.grammar.model import Schema
from ktdsl.grammar.params import Params
from ktdsl.grammar.parser import parse_text
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.state import StateVariables
from ktdsl.runtime.terms import term_text
from ktdsl.runtime.wm import Resource, WorkingMemory

# Two far-object motions compete for the arm; b's object is nearer, so without weights b wins.
JOB = """
schema(job, [(foa1(a), true{weight}), (foa2(b), true)], never.done).
primitive foa1(a) = linear(frame: a, duration: 1.0000, goal: [0.0000, 0.0000, 0.0000, 1.0000, 0.0000, 0.0000, 0.0000]).
primitive foa2(b) = linear(frame: b, duration: 1.0000, goal: [0.0000, 0.0000, 0.0000, 1.0000, 0.0000, 0.0000, 0.0000]).
"""


def working_memory(text: str, task: str) -> tuple[WorkingMemory, StateVariables]:
    statements = parse_text(text).statements
    root = next(s.head for s in statements if isinstance(s, Schema) and term_text(s.head) == task)
    state = StateVariables()
    return WorkingMemory(LTM.from_statements(statements, Params(), root), state), state


def arm_winner(weight: str) -> tuple[str, float, float]:
    wm, _ = working_memory(JOB.format(weight=weight), "job")
    wm.update(0.0, {"a": 1.0, "b": 0.5})
    return (wm.winners[Resource.ARM].text, wm.emphasis(wm.find("foa1(a)")), wm.emphasis(wm.find("foa2(b)")))


def test_nearer_sibling_wins_without_weights():
    winner, e_a, e_b = arm_winner("")
    assert winner == "foa2(b)"
    assert (e_a, e_b) == pytest.approx((1 / 0.55, 1 / 0.325))


def test_heavier_sibling_wins_the_conflict_it_would_lose():
    winner, e_a, e_b = arm_winner(", 2")
    assert winner == "foa1(a)"
    assert (e_a, e_b) == pytest.approx((2 / 0.55, 1 / 0.325))


def test_explicit_weight_one_is_the_default():
    assert arm_winner(", 1") == arm_winner("")


def test_weight_scales_the_top_down_term_and_multiplies_down_the_tree():
    text = """
    schema(job, [(sub, true, 3), (x, true)], never.done).
    schema(sub, [(y(p), true, 0.5), (z(q), true)], never.done).
    open x -> x.ok.
    open y(Obj) -> y.ok.
    open z(Obj) -> z.ok.
    """
    wm, state = working_memory(text, "job")
    mu = lambda text: wm.magnitude(wm.find(text))  # noqa: E731
    wm.update(0.0, {})
    assert [mu(t) for t in ("job", "sub", "x", "y(p)", "z(q)")] == [1.0, 3.0, 1.0, 1.5, 3.0]
    state.set("x.ok")
    wm.update(1.0, {}, force=True)
    # job has one accomplished child (k = 1): sub gets 3·(1 + 1), and y half of sub's.
    assert [mu(t) for t in ("sub", "y(p)", "z(q)")] == [6.0, 3.0, 6.0]
    wm.cue("p")
    wm.cue("q")
    wm.update(2.0, {}, force=True)
    # A cue is added after the weight: it raises a light child as much as a heavy one.
    assert [mu(t) for t in ("sub", "y(p)", "z(q)")] == [6.0, 4.0, 7.0]
