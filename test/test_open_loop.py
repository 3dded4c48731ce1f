from nao_walk.lipm import ComState, GaitCommand, GaitMode, Side, Step, StepCommand
from nao_walk.strategies.open_loop import OpenLoopModel

CMD = GaitCommand(mode=GaitMode.WALK, command=StepCommand(0.1), support=Side.LEFT,
                  other_sole=Step(0.0, -0.1, 0.0))


def _run(offset: float):
    m = OpenLoopModel()
    outs = []
    for i in range(150):
        com = ComState(0.01 * offset * i, -0.035, 0.0, 0.0) if i else ComState(0.0, -0.035, 0.0, 0.0)
        outs.append(m.update(i * 0.01, com, m.side, CMD))
    return outs


def test_measurements_after_the_start_do_not_change_the_plan():
    a, b = _run(0.0), _run(1.0)
    assert [o.prediction for o in a] == [o.prediction for o in b]
    assert [o.t_e for o in a] == [o.t_e for o in b]
    assert sum(o.switched for o in a) >= 3
    # the speed PI sees the model, not the measurement
    assert a[-1].measured == b[-1].measured


def test_closed_loop_flag_says_whether_the_estimator_is_alive():
    m = OpenLoopModel()
    assert m.update(0.0, ComState(0.0, -0.035, 0.0, 0.0), Side.LEFT, CMD).closed_loop
    assert m.update(0.01, ComState(0.0, -0.035, 0.0, 0.0), Side.LEFT, CMD).closed_loop
    out = m.update(0.02, None, None, CMD)
    assert not out.closed_loop and out.active
