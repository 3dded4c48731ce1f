"""FeedbackHold: a cycle waits for the previous cycle's feedback, without a timer."""
from nao_walk.nodes.feedback_hold import FeedbackHold

MS = 10_000_000   # one 10 ms cycle [ns]


class Recorder:
    def __init__(self, hold: FeedbackHold) -> None:
        self.hold = hold
        self.ran: list[tuple[int, bool, int | None]] = []   # (cycle, fresh, feedback seen)

    def offer(self, k: int) -> None:
        self.hold.offer(k * MS, lambda fresh: self.ran.append((k, fresh, self.hold.feedback_ns)))


def _in_time(r: Recorder, n: int) -> None:
    """Cycles 0..n-1, each answered by its feedback before the next."""
    for k in range(n):
        r.offer(k)
        r.hold.feedback(k * MS)


def test_cycles_run_at_once_while_feedback_is_in_time():
    r = Recorder(FeedbackHold())
    for k in range(5):
        r.offer(k)
        r.hold.feedback(k * MS)
    assert [c for c, _, _ in r.ran] == list(range(5))
    assert all(fresh for _, fresh, _ in r.ran)
    assert r.hold.counts.held == 0 and r.hold.counts.stale == 0


def test_a_cycle_ahead_of_its_feedback_runs_when_the_feedback_arrives():
    r = Recorder(FeedbackHold())
    _in_time(r, 3)
    r.offer(3)
    r.offer(4)             # arrives before the feedback of cycle 3
    assert [c for c, _, _ in r.ran] == [0, 1, 2, 3] and r.hold.holding
    r.hold.feedback(3 * MS)
    assert r.ran[-1] == (4, True, 3 * MS)       # ran with the feedback it needed
    assert r.hold.counts.held == 1 and r.hold.counts.stale == 0


def test_a_lost_feedback_delays_by_one_cycle_at_most_then_nothing_is_held():
    r = Recorder(FeedbackHold())
    _in_time(r, 3)
    r.offer(3)             # the feedback of 3 is lost
    r.offer(4)             # held
    r.offer(5)             # 4 runs stale first; the chain is broken so 5 runs at once
    assert [(c, fresh) for c, fresh, _ in r.ran][-3:] == [(3, True), (4, False), (5, False)]
    assert not r.hold.holding and r.hold.counts.stale == 2
    r.hold.feedback(5 * MS)
    r.offer(6)
    r.hold.feedback(6 * MS)
    r.offer(7)
    assert r.ran[-2:] == [(6, True, 5 * MS), (7, True, 6 * MS)]


def test_nothing_is_held_before_the_first_feedback():
    r = Recorder(FeedbackHold())
    for k in range(4):
        r.offer(k)
    assert [c for c, _, _ in r.ran] == [0, 1, 2, 3]
    assert r.hold.counts.stale == 0 and not r.hold.holding


def test_a_clock_restart_forgets_the_chain_and_drops_the_held_cycle():
    r = Recorder(FeedbackHold())
    _in_time(r, 3)
    r.offer(3)
    r.offer(4)             # held
    r.offer(0)             # /sim/reset: stamps start again
    assert [c for c, _, _ in r.ran][-2:] == [3, 0] and not r.hold.holding
    assert r.hold.feedback_ns is None


def test_without_hold_a_late_feedback_is_only_counted():
    r = Recorder(FeedbackHold(hold=False))
    _in_time(r, 3)
    r.offer(3)
    r.offer(4)             # the feedback of 3 is late: runs at once with that of 2
    assert r.ran[-1] == (4, False, 2 * MS) and not r.hold.holding
    assert r.hold.counts.stale == 1 and r.hold.counts.held == 0
