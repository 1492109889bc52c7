"""Output schedules: by steps, by simulated time, by wall time."""

import time

from pulph.outputs import Schedule, step_count_to


def test_schedule_by_steps_and_by_simulated_time():
    s = Schedule(steps=4)
    assert [k for k in range(1, 13) if s.due(k, 0.0, 0.1)] == [4, 8, 12]
    t = Schedule(sim_time=0.27)
    # the step nearest to each multiple of 0.27 s: 0.3, 0.5, 0.8 s (1.08 s is past the end)
    assert [k for k in range(1, 11) if t.due(k, 0.1 * k, 0.1)] == [3, 5, 8]
    assert not Schedule().due(5, 1.0, 0.1)


def test_schedule_by_wall_time():
    s = Schedule(wall=0.05)
    s.done()
    assert not s.wall_due()
    time.sleep(0.06)
    assert s.wall_due()
    assert not Schedule().wall_due()  # 0 = off


def test_step_count_reaches_the_end_time():
    assert step_count_to(1.0, 0.1) == 10 and step_count_to(1.05, 0.1) == 11
