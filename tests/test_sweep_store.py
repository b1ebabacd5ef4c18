"""The results folder: parts as results arrive, merging, duplicates, damaged files."""

import json

import pyarrow.parquet as pq
import pytest

from loopmodes.errors import InputError
from loopmodes.sweep.classify import Classification
from loopmodes.sweep.family import parse_family
from loopmodes.sweep.store import COMPACT, ResultStore, comparable, sweep_metadata

SIZE = COMPACT + 44


def family(size=SIZE):
    return parse_family(
        f'name = "scaled"\nbase = "rrrrs-perpendicular"\n'
        f"[parameters]\nr = {{ from = 1, to = {size}, count = {size} }}\n",
        source="scaled.toml",
    )


def row(member: int, transitions: int = 0) -> dict:
    result = Classification("ok", "exact", dofs=(1,), transitions=transitions, residual=0.0)
    return {"member": member, "timeout": 20.0, **result.row()}


def test_parts_are_merged_sorted_and_unique(tmp_path):
    store = ResultStore.open(tmp_path / "out", family())
    order = [(7 * k) % SIZE for k in range(SIZE)]  # every member once, out of order
    for member in order:
        store.write([row(member)])
    store.write([row(3, transitions=99)])  # written last: a recomputation, it wins
    assert len(list((tmp_path / "out" / "parts").glob("part-*.parquet"))) <= COMPACT
    table = store.table()
    assert table["member"].to_pylist() == list(range(SIZE))
    assert table["r"].to_pylist() == [float(k + 1) for k in range(SIZE)]
    assert table["parameters"][0].as_py() == "r=1"
    assert table["transitions"][3].as_py() == 99
    assert table["transitions"][4].as_py() == 0
    final = store.finish()
    assert final is not None and not (tmp_path / "out" / "parts").exists()
    again = ResultStore.open(tmp_path / "out", family())
    assert again.finished and len(again.done()) == SIZE
    on_disk = pq.read_table(tmp_path / "out" / "results.parquet")
    assert comparable(on_disk).equals(comparable(final))
    meta = sweep_metadata(on_disk)
    assert meta["fingerprint"] == family().fingerprint and meta["members"] == SIZE


def test_an_unfinished_store_writes_no_final_table(tmp_path):
    store = ResultStore.open(tmp_path, family(4))
    store.write([row(0), row(2)])
    assert store.finish() is None
    assert not (tmp_path / "results.parquet").exists()
    assert store.done().tolist() == [0, 2]


def test_a_damaged_part_is_computed_again(tmp_path):
    store = ResultStore.open(tmp_path, family(4))
    store.write([row(0)])
    store.write([row(1)])
    parts = sorted((tmp_path / "parts").glob("part-*.parquet"))
    parts[1].write_bytes(parts[1].read_bytes()[:40])  # e.g. a disk that filled up
    assert ResultStore.open(tmp_path, family(4)).done().tolist() == [0]


def test_manifest_names_the_family(tmp_path):
    ResultStore.open(tmp_path, family(4))
    manifest = json.loads((tmp_path / "sweep.json").read_text())
    assert manifest["family"] == "scaled" and manifest["members"] == 4
    (tmp_path / "sweep.json").write_text("{not json")
    with pytest.raises(InputError, match="is not a sweep manifest"):
        ResultStore.open(tmp_path, family(4))


def test_a_parameter_named_like_a_column_is_refused(tmp_path):
    text = perpendicular_with("status")
    with pytest.raises(InputError, match=r"parameters\.status: a varied parameter may not"):
        ResultStore.check(tmp_path / "out", parse_family(text, source="f.toml"))
    assert not (tmp_path / "out").exists()


def perpendicular_with(name: str) -> str:
    from test_sweep_family import perpendicular_family

    return perpendicular_family(f'r = 1\n{name} = {{ values = ["pi/2"] }}').replace(
        '"alpha3"', f'"{name}"'
    )


def test_pending_members_across_blocks():
    import numpy as np

    from loopmodes.sweep.runner import BLOCK, pending_members

    size = 2 * BLOCK + 5
    done = np.array([0, 1, 2, 5, BLOCK - 1, BLOCK, 2 * BLOCK + 4])
    again = np.array([1, BLOCK])
    expected = [k for k in range(size) if k not in set(done.tolist()) - {1, BLOCK}]
    assert list(pending_members(size, done, again)) == expected
