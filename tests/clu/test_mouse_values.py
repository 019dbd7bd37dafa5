"""CLUCalc's mouse values (CCLUCodeBase::Mouse, GetMouseValueFunc): a mouse mode's rotation angles (button 1, in
radians) and translation (button 2), given to a run as Event.mouse (the viewer's drags), 0 where not dragged."""

from __future__ import annotations

import math

import pytest

from cgalab import clu
from cgalab.clu.events import Event

DRAGGED = Event(mouse=((1, (math.pi / 2, 0.25, -0.5), (1.0, 2.0, 3.0)), (9, (0.0, 0.0, 0.1), (0.0, -4.0, 0.0))))


def printed(source, event=DRAGGED):
    return dict(clu.run(source, event=event).prints)


def test_mouse_reads_the_modes_rotation_and_translation_by_axis():
    values = printed("?r1 = Mouse(1, 1, 1); ?r3 = Mouse(1, 1, 3); ?t2 = Mouse(1, 2, 2); ?z = Mouse(9, 2, 2);")
    assert float(values.pop("r1")) == pytest.approx(math.pi / 2, rel=1e-4)  # printed to CLUCalc's precision
    assert values == {"r3": "-0.5", "t2": "2", "z": "-4"}


def test_get_mouse_value_is_the_list_of_the_three():
    assert printed("?t = GetMouseValue(1, 2); ?r = GetMouseValue(9, 1);") == {"t": "[1, 2, 3]", "r": "[0, 0, 0.1]"}


def test_a_mode_not_dragged_and_a_run_without_mouse_values_read_zero():
    assert printed("?a = Mouse(5, 1, 2); ?b = GetMouseValue(5, 2);") == {"a": "0", "b": "[0, 0, 0]"}
    assert printed("?a = Mouse(1, 2, 3);", Event()) == {"a": "0"}


def test_a_rotor_from_the_mouse_turns_as_the_drag_says():
    # Mouse1.clu's idea: the rotation angle of mode 1 about axis 1 turns e2 into e3 for a quarter turn
    source = "DefVarsE3(); R = RotorE3(1, 0, 0, Mouse(1, 1, 1)); ?y = R * e2 * ~R;"
    text = printed(source)["y"]
    assert "e3" in text and "e2" not in text.replace("e2^", "")


@pytest.mark.parametrize("call, message", [
    ("Mouse(0, 1, 1)", "range 1 to 9"), ("Mouse(10, 1, 1)", "range 1 to 9"), ("Mouse(1, 3, 1)", "button"),
    ("Mouse(1, 1, 4)", "axis"), ("GetMouseValue(1, 0)", "button"), ('Mouse("a", 1, 1)', "numbers"),
])
def test_out_of_range_modes_buttons_and_axes_are_errors_as_in_clucalc(call, message):
    with pytest.raises(clu.ScriptError, match=message):
        clu.run(f"?x = {call};")
