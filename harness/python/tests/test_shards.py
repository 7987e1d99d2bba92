"""slab_shard and merge: partials that merge into the unsharded run bit for bit, mixed
with the command line's, and the command line's refusals."""

import _thread
import json
import threading
import time

import numpy as np
import pytest
import sss_hybrid as sss_py
from conftest import SCENES, without_seconds

RUN = dict(photons=30_000, seed=7, g=0.3, eta=1.2, bins=40)
FLAGS = ["--photons", 30_000, "--seed", 7, "--g", 0.3, "--eta", 1.2, "--bins", 40]


@pytest.mark.parametrize("method", ["mc", "hybrid-paper", "hybrid-nearest", "dipole"])
def test_the_merge_of_the_shards_is_the_run(tmp_path, method):
    whole = sss_py.slab(method, **RUN)
    paths = []
    for i in range(3):
        path = tmp_path / f"part-{i}.sssp"
        info = sss_py.slab_shard(method, **RUN, threads=1 + i % 2, shard=(i, 3), path=path)
        assert info["path"] == path and info["shard"] == (i, 3)
        assert info["total_photons"] == 30_000 and info["chunks"][2] == 8
        paths.append(path)
    merged = sss_py.merge(list(reversed(paths)))
    assert without_seconds(merged.to_dict()) == without_seconds(whole.to_dict())
    assert np.array_equal(merged.R, whole.R) and merged.rd_total == whole.rd_total


def test_python_and_command_line_partials_are_one_format(sss, tmp_path):
    mine = tmp_path / "a.sssp"
    theirs = tmp_path / "b.sssp"
    sss_py.slab_shard("hybrid", **RUN, shard=(0, 2), path=mine)
    sss("slab", "--method", "hybrid", *FLAGS, "--shard", "1/2", "--partial", theirs, "--quiet")
    merged = sss_py.merge([mine, theirs])
    cli = json.loads(sss("merge", mine, theirs, "--json"))
    assert without_seconds(merged.to_dict()) == without_seconds(cli)
    assert without_seconds(merged.to_dict()) == without_seconds(sss_py.slab("hybrid", **RUN).to_dict())


def test_a_run_of_every_method_merges_to_a_list(sss, tmp_path):
    path = tmp_path / "all.sssp"
    sss("slab", "--method", "all", *FLAGS, "--partial", path, "--quiet")
    merged = sss_py.merge([path])
    assert [r.method_name for r in merged] == ["mc", "hybrid-paper", "dipole"]
    for r in merged:
        assert without_seconds(r.to_dict()) == without_seconds(sss_py.slab(r.method_name, **RUN).to_dict())


def test_render_partials_merge_to_the_render(sss, tmp_path):
    scene = SCENES / "shadow.toml"
    paths = [tmp_path / f"r-{i}.sssp" for i in range(2)]
    for i, p in enumerate(paths):
        sss("render", scene, "--spp", 16, "--seed", 4, "--shard", f"{i}/2", "--partial", p, "--quiet")
    merged = sss_py.merge(paths)
    whole = sss_py.render(scene, spp=16, seed=4)
    assert isinstance(merged, sss_py.RenderResult) and not merged.stopped
    assert np.array_equal(merged.image.view(np.uint32), whole.image.view(np.uint32))
    with pytest.warns(RuntimeWarning, match="incomplete set"):
        half = sss_py.merge(paths[:1], allow_partial=True)
    assert half.stopped and half.spp == 8


def test_merge_refuses_what_sss_merge_refuses(sss_error, tmp_path):
    paths = [tmp_path / f"p-{i}.sssp" for i in range(3)]
    for i, p in enumerate(paths):
        sss_py.slab_shard("mc", **RUN, shard=(i, 3), path=p)
    with pytest.raises(ValueError) as caught:
        sss_py.merge(paths[:2])
    assert "cannot merge an incomplete set: missing shard 2/3" in str(caught.value)
    with pytest.warns(RuntimeWarning, match=r"20480 of 30000 photons"):
        partial = sss_py.merge(paths[:2], allow_partial=True)
    assert partial.photons == 20480
    with pytest.raises(ValueError, match="duplicate"):
        sss_py.merge([paths[0], paths[0], paths[1], paths[2]])
    other = tmp_path / "other.sssp"
    sss_py.slab_shard("mc", **{**RUN, "seed": 8}, shard=(2, 3), path=other)
    with pytest.raises(ValueError) as caught:
        sss_py.merge([paths[0], paths[1], other])
    assert str(caught.value) == sss_error("merge", paths[0], paths[1], other)
    junk = tmp_path / "junk.sssp"
    junk.write_bytes(b"not a partial")
    with pytest.raises(ValueError) as caught:
        sss_py.merge([junk])
    assert str(caught.value) == sss_error("merge", junk)
    with pytest.raises(OSError):
        sss_py.merge([tmp_path / "missing.sssp"])
    with pytest.raises(ValueError, match="no partial files"):
        sss_py.merge([])


def test_shard_errors(tmp_path):
    for shard, words in [((3, 3), "shard"), ((0, 0), "shard"), ((-1, 2), "shard")]:
        with pytest.raises(ValueError, match=words):
            sss_py.slab_shard("mc", photons=100, shard=shard, path=tmp_path / "x.sssp")
    with pytest.raises(TypeError):
        sss_py.slab_shard("mc", photons=100, path=tmp_path / "x.sssp")
    assert not (tmp_path / "x.sssp").exists()
    a_file = tmp_path / "a-file"
    a_file.write_text("")
    with pytest.raises(OSError, match="a-file"):
        sss_py.slab_shard("mc", photons=100, shard=(0, 1), path=a_file / "part.sssp")


def test_ctrl_c_stops_a_shard_and_leaves_no_file(tmp_path):
    path = tmp_path / "big.sssp"

    def interrupt():
        time.sleep(0.4)
        _thread.interrupt_main()

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        sss_py.slab_shard("mc", photons=10**12, ratio=10_000.0, shard=(0, 1), path=path)
    assert list(tmp_path.iterdir()) == []
