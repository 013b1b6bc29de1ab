"""Unification, substitution and instantiation of terms and conditions."""

from ktdsl.grammar.model import Atom, Var
from ktdsl.runtime.terms import (
    condition_text,
    is_ground,
    specificity,
    substitute,
    substitute_condition,
    target,
    term_text,
    unify,
)
from tests.runtime.build import cond, term


def test_unify_binds_variable_to_atom():
    assert unify(term("add(Obj)"), term("add(water)")) == {"Obj": Atom(name="water")}


def test_unify_fails_on_functor_arity_and_atom_clash():
    assert unify(term("add(Obj)"), term("take(water)")) is None
    assert unify(term("add(Obj)"), term("add(water, cup)")) is None
    assert unify(term("add(coffee)"), term("add(water)")) is None


def test_unify_nested_compounds_and_shared_variables():
    b = unify(term("put(X, on(X, Y))"), term("put(cup, on(cup, table))"))
    assert b == {"X": Atom(name="cup"), "Y": Atom(name="table")}
    assert unify(term("put(X, on(X, Y))"), term("put(cup, on(jar, table))")) is None


def test_unify_variable_to_variable_then_atom():
    b = unify(term("f(X, X)"), term("f(Y, water)"))
    assert substitute(term("g(X, Y)"), b) == term("g(water, water)")


def test_unify_extends_existing_bindings():
    assert unify(term("say(i, add, Obj)"), term("say(i, add, water)"), {"Obj": Atom(name="coffee")}) is None


def test_instantiation_substitutes_terms_and_conditions():
    b = {"Obj": Atom(name="water")}
    assert term_text(substitute(term("pour(Obj)"), b)) == "pour(water)"
    assert condition_text(substitute_condition(cond("Obj.taken & ~hand.free"), b)) == "water.taken & ~hand.free"


def test_unbound_variables_stay():
    assert substitute(term("take(Obj)"), {}) == term("take(Obj)")
    assert substitute(Var(name="X"), {"Y": Atom(name="a")}) == Var(name="X")


def test_groundness_specificity_target():
    assert is_ground(term("take(water)")) and not is_ground(term("take(Obj)"))
    assert specificity(term("take(water)")) > specificity(term("take(Obj)"))
    assert target(term("take(water)")) == "water"
    assert target(term("preparecoffee")) == "world"
    assert target(term("take(Obj)")) == "world"
