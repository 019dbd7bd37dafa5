"""The iiwa's page in a real browser with the closed-form IK: the swivel slider and the branch selector are shown,
the swivel turns the elbow while the hand stays, and a branch that cannot take the target greys the robot out."""

from __future__ import annotations

import numpy as np
from robot_models import IIWA_HOME


def state(page):
    return page.evaluate("""({ q: [...window.cgalab.q], tip: window.cgalab.tip(), answer: window.cgalab.analytic,
                               count: window.cgalab.analytics, dimmed: window.cgalab.dimmed(),
                               circle: window.cgalab.elbowCircle(),
                               status: document.getElementById('status').textContent })""")


def answered(page, after):
    page.wait_for_function(f"window.cgalab.idle() && window.cgalab.analytics > {after}", timeout=60000)
    return state(page)


def test_the_swivel_turns_the_elbow_and_the_hand_stays(iiwa, robot_page):
    page = robot_page(iiwa)
    chain = iiwa.chain
    first = answered(page, 0)  # the page asks at once, from the robot as it stands: nothing moves
    assert page.locator("#analytic").is_visible() and page.locator("#swivel").is_visible()
    names = page.locator("#branches button").all_inner_texts()
    assert names == first["answer"]["branches"] and len(names) == 8
    np.testing.assert_allclose(first["q"], IIWA_HOME, atol=1e-9)
    assert not first["dimmed"] and first["circle"] is not None
    valid = first["answer"]["valid"]
    classes = page.locator("#branches button").evaluate_all("buttons => buttons.map(b => b.className)")
    assert [c.split()[0] == "valid" for c in classes] == valid and "selected" in classes[first["answer"]["branch"]]

    # a branch outside the limits here: the robot stays where it was, greyed, and the status says why
    k = valid.index(False)
    page.evaluate(f"window.cgalab.setBranch({k})")
    refused = answered(page, first["count"])
    assert refused["answer"]["branch"] == k and refused["dimmed"] and refused["q"] == first["q"]
    assert "greyed" in refused["status"]
    page.evaluate(f"window.cgalab.setBranch({first['answer']['branch']})")
    back = answered(page, refused["count"])
    assert not back["dimmed"] and back["q"] == first["q"]

    page.evaluate("window.cgalab.setSwivel(0.6)")
    turned = answered(page, back["count"])
    assert turned["answer"]["swivel"] == 0.6 and not turned["dimmed"]
    assert np.abs(np.subtract(turned["q"], first["q"])).max() > 0.1  # the joints moved ...
    np.testing.assert_allclose(turned["tip"], first["tip"], atol=1e-6)  # ... the drawn hand did not
    np.testing.assert_allclose(chain.forward(turned["q"]).matrix, chain.forward(IIWA_HOME).matrix, atol=1e-9)
    assert abs(float(page.locator("#swivel").input_value()) - 0.6) < 1e-9
