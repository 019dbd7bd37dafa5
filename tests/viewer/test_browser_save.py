"""The page's save button: a save says where it wrote, a failed save shows the server's message."""

from __future__ import annotations


def test_a_failed_save_shows_its_message(viewer, tmp_path):
    page = viewer("?a = 1;\n")
    script = tmp_path / "script0.clu"  # the fixture's first script
    page.click("#save")
    page.wait_for_function("document.getElementById('status').textContent.startsWith('saved')", timeout=10000)
    assert script.read_text() == "?a = 1;\n"
    script.unlink()
    script.mkdir()
    page.click("#save")
    page.wait_for_function("document.getElementById('status').textContent.startsWith('not saved')", timeout=10000)
    status = page.locator("#status")
    assert "is a directory" in status.inner_text() and str(script) in status.inner_text()
    assert status.get_attribute("class") == "error"
