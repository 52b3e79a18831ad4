"""A field string on the wall (Aarsnes & Shor 2018), small enough to run in a test."""

import collections

import pytest

from hybridrill import simulate
from hybridrill.components import field_string, synthetic_geometry


@pytest.fixture(scope="module")
def string20():
    return field_string(synthetic_geometry(2500.0), 20).compose()


def test_twenty_cells_start_up_and_stick_slip_for_30_s(string20):
    """From rest at 60 rpm: the cells on the wall break away one after the other and stick
    and slip. Cells can sit exactly at their static torque (stuck, with their neighbours
    stuck); the entry cascade then must not send one back and forth between stick and
    transition (it did, 100 times at one instant, before the leaving rule stopped testing a
    component it had just moved)."""
    result = simulate(string20, 30.0, dense=False)
    assert result.status == "completed"
    edges = result.trace.edges
    assert {e.split(".")[0] for e in edges} >= {f"cell{i}" for i in range(13, 21)}
    assert any(e.endswith("slip->stick") or e.endswith("slip->transition") for e in edges)
    per_instant = collections.Counter(
        (round(v.t_end, 12), v.edge.split(".")[0]) for v in result.trace if v.edge
    )
    assert max(per_instant.values()) <= 3  # an edge and its cascade, not a ping-pong


def test_both_backends_take_the_same_edges_on_a_field_string(string20):
    runs = [
        simulate(string20, 3.0, backend=b, dense=False, rtol=1e-10, atol=1e-12)
        for b in ("compiled", "scipy")
    ]
    a, b = ([(v.t_end, v.edge) for v in r.trace if v.edge] for r in runs)
    assert [e for _, e in a] == [e for _, e in b]
    assert max(abs(x - y) for (x, _), (y, _) in zip(a, b)) < 1e-6
