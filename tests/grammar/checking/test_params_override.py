"""Params overridden from outside a task file (``kt bench sweep``): validated, and the file left as it is."""

from pathlib import Path

import pytest

from ktdsl.errors import KtError
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.params import Params

POUR = Path(__file__).resolve().parents[3] / "tasks/pour.kt"


def test_an_override_replaces_only_the_names_it_gives():
    params = Params(dmp_stiffness=50.0).overridden({"proximity_radius": 0.15})
    assert params.proximity_radius == 0.15 and params.dmp_stiffness == 50.0


@pytest.mark.parametrize(("values", "message"), [
    ({"radius": 0.1}, "unknown param(s) radius; valid names: proximity_radius, dmp_stiffness"),
    ({"proximity_radius": 0.0}, "param proximity_radius = 0.0: input should be greater than 0"),
    ({"lambda_min": 2.0}, "param lambda_min (2.0) must be below lambda_max (1.0)"),
])
def test_a_bad_override_is_a_clear_error(values, message):
    with pytest.raises(KtError) as raised:
        Params().overridden(values)
    assert message in str(raised.value)


def test_a_program_with_params_keeps_its_file_and_its_other_params():
    before = POUR.read_bytes()
    program = load_valid_program(POUR)
    swept = program.with_params({"proximity_radius": 0.1})
    assert swept.params.proximity_radius == 0.1
    assert swept.params.model_dump(exclude={"proximity_radius"}) == program.params.model_dump(
        exclude={"proximity_radius"})
    assert swept.statements() == program.statements() and POUR.read_bytes() == before
    assert program.with_params({}) is program
