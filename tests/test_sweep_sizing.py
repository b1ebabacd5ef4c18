"""Tasks sized by time: one member first, doubling toward the target, smaller at the end."""

from test_sweep_engines import generic_family

from loopmodes.sweep.sizing import MAX_CHUNK, TaskSizer, chunks


def sizes(sizer: TaskSizer, member_seconds: float, tasks: int) -> list[int]:
    out = []
    for _ in range(tasks):
        size = sizer.next_size()
        out.append(size)
        sizer.record([{"seconds": member_seconds}] * size)
    return out


def test_tasks_grow_from_one_member_toward_the_target():
    # 0.1 s per member, 3 s per task: 30 members, reached by doubling
    assert sizes(TaskSizer(2, 10**6), 0.1, 7) == [1, 2, 4, 8, 16, 30, 30]
    # members of a minute: one per task, whatever their number
    assert sizes(TaskSizer(2, 10**6), 60.0, 4) == [1, 1, 1, 1]
    # very fast members: never more than MAX_CHUNK
    assert max(sizes(TaskSizer(2, 10**6), 1e-4, 12)) == MAX_CHUNK


def test_the_last_tasks_are_small_and_every_member_is_sent_once():
    sizer = TaskSizer(2, 100)
    sent = []
    while sizer.unsent > 0:
        sent.append(sizer.next_size())
        sizer.record([{"seconds": 0.01}] * sent[-1])
    assert sum(sent) == 100
    assert max(sent) <= 100 / (4 * 2) + 1 and sent[-1] <= 2  # a few tasks per worker left
    family = generic_family(20)
    sizer = TaskSizer(2, 20, fixed=3)
    members = [i for chunk in chunks(family, range(20), sizer, 5.0) for i in chunk.indices]
    assert members == list(range(20))
    fixed = chunks(family, range(7), TaskSizer(1, 7, fixed=3), 5.0)
    assert [len(c.members) for c in fixed] == [3, 3, 1]
