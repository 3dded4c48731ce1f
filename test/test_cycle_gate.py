"""CycleGate: input k waits for the feedback of k-1; a silent feedback source never stalls."""
from __future__ import annotations

from nao_walk.nodes.cycle_gate import CycleGate

MS = 1_000_000


def test_first_input_passes_then_each_waits_for_the_previous_feedback():
    g: CycleGate[str] = CycleGate()
    assert g.offer(0, 'k0') == ['k0']
    assert g.offer(10 * MS, 'k1') == [] and g.holding      # feedback of k0 not in yet
    assert g.feedback(0) == ['k1'] and not g.holding
    assert g.feedback(10 * MS) == []                       # nothing held
    assert g.offer(20 * MS, 'k2') == ['k2']                # feedback of k1 already in
    assert g.released_late == 0


def test_feedback_order_is_what_a_loaded_machine_may_deliver():
    # the next cycle's input overtakes the feedback: it is held, not run with stale feedback
    g: CycleGate[int] = CycleGate()
    run = []
    run += g.offer(0, 0)
    for k in range(1, 50):
        run += g.offer(k * 10 * MS, k)          # input k arrives before feedback k-1
        assert run[-1] == k - 1
        run += g.feedback((k - 1) * 10 * MS)
        assert run[-1] == k
    assert run == list(range(50)) and g.released_late == 0


def test_silent_feedback_source_releases_late_then_bypasses_then_recovers():
    g: CycleGate[int] = CycleGate(bypass_after=2)
    assert g.offer(0, 0) == [0]
    assert g.offer(10 * MS, 1) == []
    assert g.offer(20 * MS, 2) == [1]            # newer input: held one released late
    assert g.offer(30 * MS, 3) == [2, 3]         # second miss: bypassing from now on
    assert g.bypassing and g.released_late == 2
    assert g.offer(40 * MS, 4) == [4]
    # the feedback source is back (answers cycle 3, the one before the last released)
    assert g.feedback(30 * MS) == []
    assert not g.bypassing
    assert g.offer(50 * MS, 5) == []             # gated again: waits for feedback of 4
    assert g.feedback(40 * MS) == [5]


def test_older_or_repeated_input_does_not_replace_the_held_one():
    g: CycleGate[str] = CycleGate()
    g.offer(0, 'a')
    assert g.offer(10 * MS, 'b') == []
    assert g.offer(10 * MS, 'b again') == [] and g.offer(5 * MS, 'old') == []
    assert g.feedback(0) == ['b']
