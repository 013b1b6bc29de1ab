"""kt import seed: SEED's Prolog LTM to task-language statements (ktdsl/grammar/seed/importer.py)."""

import pytest

from ktdsl.errors import KtError, KtSemanticError
from ktdsl.grammar.checker import Severity, check_file
from ktdsl.grammar.formatter import format_statement
from ktdsl.grammar.seed.importer import import_seed, import_seed_text, parse_map_rule
from tests.grammar.support import FIXTURES

SEED = FIXTURES / "seed"
CORPUS = sorted(SEED.glob("*.prolog"))

ISSUE_EXAMPLE = (
    ":- dynamic schema/2.\n"
    "schema(add(OBJ), [[subtask(take, OBJ), 1, [kukahand.free]], [subtask(poor, OBJ), 1, [OBJ.taken]]]).\n"
    'schema(preparecoffee, [[add(water), 1, ["TRUE"]], [add(coffee), 1, ["TRUE"]],'
    " [use(spoon), 1, [water.used, coffee.used]]]).\n"
    "schema(subtask(_, _), []).\n"
    "goal(add(Obj), [Obj.used]).\n"
    "goal(subtask(take, Obj), [Obj.taken]).\n"
    "goal(preparecoffee, [spoon.used]).\n"
)


def statements(result) -> list[str]:
    return [" ".join(line.strip() for line in format_statement(s).splitlines()) for s in result.statements]


def test_the_issue_example():
    result = import_seed_text(ISSUE_EXAMPLE, "ltm.prolog")
    assert statements(result) == [
        "schema(add(OBJ), [(subtask(take, OBJ), kukahand.free), (subtask(poor, OBJ), OBJ.taken)], OBJ.used).",
        "schema(preparecoffee, [(add(water), true), (add(coffee), true), (use(spoon), water.used & coffee.used)],"
        " spoon.used).",
        "open subtask(_, _) -> false.",
        "open subtask(take, Obj) -> Obj.taken.",
        "open use(spoon) -> false.",
    ]
    assert result.warnings == [
        "ltm.prolog:4: warning: subtask(_, _) has no goal, so its post-condition is false: it is never"
        " accomplished by itself",
        "ltm.prolog:3: warning: use(spoon) is not declared; it is declared open with the post-condition false",
    ]
    assert result.dropped == ["ltm.prolog:1: dropped: directive :- dynamic schema/2."]


def test_each_statement_names_its_source_line():
    lines = import_seed_text(ISSUE_EXAMPLE, "lab/ltm.prolog").text.splitlines()
    assert lines[2].endswith(").  % ltm.prolog:2")
    assert "open subtask(take, Obj) -> Obj.taken.  % ltm.prolog:6" in lines


def test_map_rules_rewrite_heads_and_children():
    rules = (parse_map_rule("subtask(take, X)=take(X)"), parse_map_rule("subtask(poor, X) = pour(X)"))
    result = import_seed_text(ISSUE_EXAMPLE, "ltm.prolog", rules)
    assert statements(result)[0] == "schema(add(OBJ), [(take(OBJ), kukahand.free), (pour(OBJ), OBJ.taken)], OBJ.used)."
    assert "open take(OBJ) -> OBJ.taken." in statements(result)
    assert "open pour(OBJ) -> false." in statements(result)


@pytest.mark.parametrize("rule", ["subtask(take, X)", "a=b=c", "f(X)=g(Y)", "f(X)='Hello'(X)"])
def test_bad_map_rules_say_why(rule):
    with pytest.raises(KtError, match="--map"):
        parse_map_rule(rule)


def test_weights_negations_and_machine_forms():
    result = import_seed(SEED / "forms.prolog")
    text = result.text
    assert "(fetch(Obj), kukahand.free & ~Obj.served, 2)" in text
    assert "(give(Obj), Obj.taken, 0.5)" in text
    assert "open give(_2231) -> _2231.served & ~_2231.taken." in text
    assert "(gripper_close(close), grasp2.done & kukahand.free)], spoon.taken)." in text
    assert "open reach3(cup) -> reach3.done." in text
    # A goal for an instance of an abstract schema gives that instance its own schema.
    assert "schema(pack(glass, crate), [(fetch(glass), true)," in text
    assert sum("dropped: " in line for line in result.dropped) == 6
    # Without a goal of its own a learned subtask takes the general one, instantiated (SEED unifies).
    assert "(gripper_close(close), approach4.done)], cup.taken)." in text


def test_a_weight_that_kt_check_refuses_is_warned_about():
    result = import_seed_text('schema(a, [[b, -1, ["TRUE"]], [c, 0, []]]).\n', "ltm.prolog")
    assert [c.weight for c in result.statements[0].children] == [-1.0, 0.0]
    assert result.warnings[:2] == ["ltm.prolog:1: warning: the weight of b is -1; kt check requires a weight > 0",
                                   "ltm.prolog:1: warning: the weight of c is 0; kt check requires a weight > 0"]


def test_learned_segments_are_open_with_a_reteach_comment():
    text = import_seed(SEED / "autosave.prolog").text
    # One comment above each of the 29 learned subtasks, one above the open segments they use.
    assert text.count("schema(subtask(") == 29
    assert text.count("re-teach them with kt teach") == 29 + 1
    assert "open preTake1(tea) -> preTake1.done." in text
    assert "(gripper_close(close), a3.done)], tea.taken)." in text


def test_a_150_line_autosave_imports_and_passes_check(tmp_path):
    source = SEED / "autosave.prolog"
    assert len(source.read_text().splitlines()) == 150
    out = tmp_path / "autosave.kt"
    out.write_text(import_seed(source).text)
    diagnostics = check_file(out)
    assert [d.render() for d in diagnostics if d.severity is Severity.ERROR] == []


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.name)
def test_every_corpus_import_passes_check(tmp_path, path):
    out = tmp_path / "imported.kt"
    out.write_text(import_seed(path).text)
    assert [d.render() for d in check_file(out) if d.severity is Severity.ERROR] == []


@pytest.mark.parametrize(("text", "message"), [
    ("schema(a, [[b, one, []]]).", "a schema child is [Behaviour, Weight, [Releaser, ...]]"),
    ("schema(a, [[b, 1, [42]]]).", "42 is not a SEED condition"),
    ("schema(a, [[b, 1, kukahand.free]]).", "a child's releaser is a list of conditions"),
    ("schema('Make tea', []).", "Make tea cannot be a behaviour"),
    ("schema(a, b).", "a schema's second argument is a list of children"),
])
def test_malformed_ltm_clauses_are_located(text, message):
    with pytest.raises(KtSemanticError) as caught:
        import_seed_text("% header\n" + text + "\n", "ltm.prolog")
    assert caught.value.location.line == 2
    assert message in caught.value.message
