"""The points a script draws that its viewer may drag (cgalab.clu.handles): numbers and free variables only."""

from cgalab.clu.handles import handles


def test_draggable_points_are_literals_or_free_variables():
    source = ":P = VecN3(1.5, -2, z);\n:Q = VecN3(1, 2, 3) ^ einf;\n:R = VecN3(a + 1, 0, 0);\n"
    found = handles(source)
    assert [h["name"] for h in found] == ["P"]
    assert found[0]["coordinates"] == [{"line": 1, "column": 12, "length": 3}, {"line": 1, "column": 17, "length": 2},
                                       {"input": "z"}]


def test_handles_measure_numbers_from_the_syntax_tree():
    source = ":P = VecN3(1.25, -2, x);\n:Q = VecN3(1e-3, 2., 3);"
    found = handles(source)
    assert found[0]["coordinates"] == [{"line": 1, "column": 12, "length": 4}, {"line": 1, "column": 18,
                                                                                  "length": 2}, {"input": "x"}]
    assert [c["length"] for c in found[1]["coordinates"]] == [4, 2, 1]


def test_a_script_that_does_not_parse_has_no_handles():
    assert handles(":P = VecN3(1, 2, 3") == []


def test_the_server_serves_the_same_function():
    from cgalab.viewer import server

    assert server.handles is handles
