"""Property: formatting any model and parsing the text back gives the same model."""

from __future__ import annotations

import string

from hypothesis import given, settings
from hypothesis import strategies as st

from ktdsl.grammar import model
from ktdsl.grammar.formatter import format_file
from ktdsl.grammar.parser import parse_text
from ktdsl.grammar.syntax_errors import KEYWORDS

RESERVED = {*KEYWORDS, "true", "false", "assign"}

names = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True).filter(lambda n: n not in RESERVED)
var_names = st.from_regex(r"[A-Z][A-Za-z0-9_]{0,4}", fullmatch=True)
atoms = st.builds(model.Atom, name=names)
variables = st.builds(model.Var, name=var_names)
terms = st.recursive(
    atoms | variables,
    lambda inner: st.builds(model.Compound, functor=names, args=st.lists(inner, min_size=1, max_size=3).map(tuple)),
    max_leaves=6,
)
state_vars = st.builds(model.StateVar, subject=atoms | variables, attribute=names)
conditions = st.recursive(
    st.builds(model.Const, value=st.booleans()) | state_vars,
    lambda inner: st.builds(model.Not, operand=inner)
    | st.builds(model.And, operands=st.lists(inner, min_size=2, max_size=3).map(tuple))
    | st.builds(model.Or, operands=st.lists(inner, min_size=2, max_size=3).map(tuple)),
    max_leaves=6,
)
strings = st.text(alphabet=string.ascii_letters + string.digits + ' ./_-"\\%', max_size=20)
fixed = st.floats(min_value=-100, max_value=100, allow_nan=False).map(lambda x: round(x, 4))
poses = st.lists(fixed, min_size=7, max_size=7).map(tuple)
param_values = st.integers(-10**6, 10**6) | st.floats(allow_nan=False, allow_infinity=False) | st.booleans() | strings
primitives = st.builds(
    model.Primitive,
    head=terms,
    motion=st.sampled_from(["dmp", "linear", "gripper"]),
    frame=names | st.just("world"),
    duration=st.floats(min_value=0, max_value=60).map(lambda x: round(x, 4)),
    start=st.none() | poses,
    goal=st.none() | poses,
    weights=st.none() | st.lists(st.lists(fixed, max_size=4).map(tuple), max_size=6).map(tuple),
    command=st.none() | st.sampled_from(["open", "close"]),
)
effects = st.builds(model.Effect, action=st.sampled_from(["set", "clear"]), var=state_vars) | st.builds(
    model.Effect, action=st.just("assign"), behavior=terms
)
statements = st.one_of(
    st.builds(model.Include, path=strings),
    st.builds(model.Scene, path=strings),
    st.builds(model.Param, name=names, value=param_values),
    st.builds(model.TaskDecl, root=terms),
    st.builds(
        model.Schema,
        head=terms,
        children=st.lists(st.builds(model.Child, behavior=terms, releaser=conditions), max_size=4).map(tuple),
        post=conditions,
    ),
    st.builds(model.OpenTask, head=terms, post=conditions),
    st.builds(model.HumanTask, head=terms, post=conditions),
    primitives,
    st.builds(model.Expect, judge=terms, at_least=st.none() | st.floats(allow_nan=False, allow_infinity=False)),
    st.builds(
        model.Rule,
        event=terms,
        guards=st.lists(terms, max_size=2).map(tuple),
        effects=st.lists(effects, min_size=1, max_size=3).map(tuple),
    ),
)
files = st.builds(model.TaskFile, statements=st.lists(statements, max_size=8).map(tuple))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(files)
def test_format_then_parse_gives_the_same_model(task_file):
    text = format_file(task_file)
    assert parse_text(text) == task_file
    assert format_file(parse_text(text)) == text


@settings(max_examples=150, deadline=None, derandomize=True)
@given(files, st.data())
def test_comments_anywhere_are_kept_and_formatting_is_idempotent(task_file, data):
    lines = format_file(task_file).splitlines()
    commented: list[str] = []
    texts: list[str] = []
    for index, line in enumerate(lines):
        if data.draw(st.booleans(), label=f"own-line before {index}"):
            texts.append(f" own {index}")
            commented.append(f"% own {index}")
        if data.draw(st.booleans(), label=f"trailing on {index}"):
            texts.append(f" trailing {index}")
            line += f"   % trailing {index}"
        commented.append(line)
    text = "\n".join(commented) + "\n"
    once = format_file(parse_text(text))
    assert format_file(parse_text(once)) == once
    assert parse_text(once).statements == parse_text(text).statements
    assert sorted(c.text for c in parse_text(once).comments) == sorted(texts)
