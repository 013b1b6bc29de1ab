"""A SEED autosave, imported, is a long-term memory the runtime expands: learned subtasks, open segments, weights."""

from ktdsl.grammar.program import load_program
from ktdsl.grammar.seed.importer import import_seed
from ktdsl.runtime.ltm import LTM, NodeKind
from ktdsl.runtime.state import StateVariables
from ktdsl.runtime.wm import Resource, WorkingMemory
from tests.grammar.support import FIXTURES


def test_imported_autosave_expands_to_its_learned_segments(tmp_path):
    imported = tmp_path / "ltm.kt"
    imported.write_text(import_seed(FIXTURES / "seed" / "autosave.prolog").text)
    root = tmp_path / "tea.kt"
    root.write_text('include "ltm.kt".\ntask preparetea.\n')
    state = StateVariables()
    wm = WorkingMemory(LTM.from_program(load_program(root)), state)
    state.set("kukahand.free")
    wm.update(0.0, {"water": 0.5, "tea": 0.5}, force=True)
    take_water = wm.find("subtask(take, water)")
    assert take_water.kind is NodeKind.ABSTRACT
    first = take_water.children[0]
    assert (first.kind, first.target) == (NodeKind.OPEN, "water")
    # add(tea) has weight 2 in preparetea, so its subtree starts with twice the magnitude of add(water)'s.
    assert wm.magnitude(wm.find("add(tea)")) == 2 * wm.magnitude(wm.find("add(water)"))
    # Only add(water)'s first segment is released (add(tea) waits for water.used): it wins the arm.
    assert wm.winners[Resource.ARM] is first
