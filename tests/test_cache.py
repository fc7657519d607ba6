"""fes.cache: keys that follow every input, entries that cannot run code, and faults survived.

Each test uses a cache folder of its own (``FES_CACHE_DIR``) and an empty memory, so the entries
it counts are its own.
"""

from __future__ import annotations

import json
import multiprocessing
import shutil
import warnings
import zipfile
from pathlib import Path
from types import MappingProxyType

import control
import numpy as np
import pytest

from fes import cache, data, pipeline, simulate


@pytest.fixture
def store(tmp_path, monkeypatch) -> Path:
    """An empty cache folder, and an empty memory, for this test."""
    root = tmp_path / "cache"
    monkeypatch.setenv(cache.DIR_VARIABLE, str(root))
    monkeypatch.delenv(cache.SWITCH_VARIABLE, raising=False)
    cache.clear_memory()
    cache.reset_statistics()
    yield root
    cache.clear_memory()


START_METHOD = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
"""Separate processes for the concurrency tests: forked where the system can (fast)."""


def computed(stage: str) -> int:
    return cache.statistics.computed.get(stage, 0)


def test_an_unchanged_folder_is_a_hit_in_memory_and_on_disk(store):
    rig = data.load()
    first = pipeline.identification(rig)
    assert computed("identification") == 1
    assert pipeline.identification(data.load()) is first
    assert cache.statistics.memory["identification"] == 1
    cache.clear_memory()
    again = pipeline.identification(data.load())
    assert computed("identification") == 1 and cache.statistics.disk["identification"] == 1
    assert again.process_gain_rad_per_A_s == first.process_gain_rad_per_A_s
    np.testing.assert_array_equal(again.model.covariance, first.model.covariance)


def test_a_changed_log_a_changed_rig_toml_and_a_new_file_are_misses(store, rig_folder):
    pipeline.identification(data.load(rig_folder))
    log = rig_folder / "identification" / "rbs_estimation_1.csv"
    lines = log.read_text().splitlines()
    last = lines[-1].split(",")
    lines[-1] = ",".join([last[0], last[1], f"{float(last[2]) + 1e-6:.6f}"])
    log.write_text("\n".join(lines) + "\n")
    pipeline.identification(data.load(rig_folder))
    assert computed("identification") == 2
    rig_toml = rig_folder / "rig.toml"
    rig_toml.write_text(rig_toml.read_text().replace("value = 322.45", "value = 321.0"))
    changed = data.load(rig_folder)
    pipeline.plants(changed)
    assert computed("identification") == 3 and computed("plants") == 1
    assert pipeline.plants(changed).ours.spring_constant_N_per_m == 321e3
    (rig_folder / "notes.txt").write_text("bench moved to room 2\n")
    pipeline.identification(data.load(rig_folder))
    assert computed("identification") == 4


def test_a_copy_of_a_folder_shares_its_entries(store, rig_folder):
    pipeline.identification(data.load())
    pipeline.identification(data.load(rig_folder))
    assert computed("identification") == 1


def test_changed_fes_sources_are_a_miss(store, tmp_path, monkeypatch):
    copy = tmp_path / "fes"
    shutil.copytree(cache.PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "PACKAGE_DIR", copy)
    rig = data.load()
    before = cache.entry_key("identification", {}, rig.content_digest)
    pipeline.identification(rig)
    edited = copy / "sim" / "scenarios.py"
    edited.write_text(edited.read_text() + "\n# edited\n")
    assert cache.entry_key("identification", {}, rig.content_digest) != before
    cache.clear_memory()
    pipeline.identification(rig)
    assert computed("identification") == 2


def test_an_edited_front_end_is_not_a_miss(store, tmp_path, monkeypatch):
    """No stage imports the book, the bench or the command line (tests/test_architecture.py), so
    a new figure or sentence keeps the pipeline's entries; the notebooks' digest still moves."""
    copy = tmp_path / "fes"
    shutil.copytree(cache.PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(cache, "PACKAGE_DIR", copy)
    rig = data.load()
    before = cache.entry_key("identification", {}, rig.content_digest)
    every_source = cache.source_digest()
    for edited in (copy / "book" / "plots.py", copy / "bench" / "export.py", copy / "cli.py"):
        edited.write_text(edited.read_text() + "\n# edited\n")
    assert cache.entry_key("identification", {}, rig.content_digest) == before
    assert cache.source_digest() != every_source


def test_parameters_and_library_versions_are_part_of_the_key(store, monkeypatch):
    digest = data.load().content_digest
    keys = {cache.entry_key("simulations", {"samples": n, "seed": 1}, digest) for n in (10, 20)}
    assert len(keys) == 2
    before = cache.entry_key("simulations", {"samples": 10, "seed": 1}, digest)
    versions = cache.library_versions() | {"scipy": "0.0"}
    monkeypatch.setattr(cache, "library_versions", lambda: versions)
    assert cache.entry_key("simulations", {"samples": 10, "seed": 1}, digest) != before


def test_results_are_frozen(store):
    rig = data.load()
    found = pipeline.identification(rig)
    with pytest.raises(ValueError):
        found.model.covariance[0, 0] = 1.0
    with pytest.raises(TypeError):
        found.model.parameters["Kp"] = 1.0
    with pytest.raises(AttributeError):
        found.model.variant = "other"
    designs = pipeline.designs(rig)
    with pytest.raises(ValueError):
        designs.ours.controller.A[0, 0] = 1.0
    with pytest.raises(ValueError):
        designs.ours.analysis.closed_loop_poles[0] = 0.0
    with pytest.raises(ValueError):
        designs.ours.weights.W1.num[0][0][0] = 1.0
    # What a caller could try does not reach the next caller.
    assert pipeline.designs(rig).ours.controller.A[0, 0] != 1.0


def test_a_hit_and_a_miss_give_the_same_result_to_the_last_bit(store):
    rig = data.load()
    fresh = pipeline.designs(rig)
    cache.clear_memory()
    loaded = pipeline.designs(rig)
    assert loaded is not fresh
    for name in ("printed", "ours", "optimal"):
        a, b = fresh.by_name(name), loaded.by_name(name)
        for matrix in "ABCD":
            np.testing.assert_array_equal(getattr(a.controller, matrix),
                                          getattr(b.controller, matrix))
        np.testing.assert_array_equal(a.analysis.closed_loop_poles, b.analysis.closed_loop_poles)
        assert a.analysis.margins == b.analysis.margins
        assert a.analysis.closed_loop_hinf_norm == b.analysis.closed_loop_hinf_norm
        assert a.gamma == b.gamma
        assert isinstance(b.plant, control.TransferFunction)
    assert loaded.feedforward_constant == fresh.feedforward_constant


def test_entries_hold_no_pickle_and_cannot_name_foreign_classes(store):
    pipeline.identification(data.load())
    [entry] = cache.entries()
    with zipfile.ZipFile(entry.path) as archive:
        names = archive.namelist()
        document = json.loads(archive.read(cache.ENTRY_MEMBER))
        for name in names:
            if name.endswith(".npy"):
                header = archive.read(name)[:200]
                assert b"'descr': '|O'" not in header
    assert document["key"]["stage"] == "identification"
    with pytest.raises(cache.CacheFormatError):
        cache.decode({"dataclass": "subprocess:Popen", "fields": {}}, {})
    with pytest.raises(cache.CacheFormatError):
        cache.encode(np.array([object()], dtype=object))
    with pytest.raises(cache.CacheFormatError):
        cache.encode({1, 2})


def test_the_encoding_keeps_types_and_broadcasts(store):
    reference = np.arange(5.0)
    value = {"tuple": (1, 2.5, None, "x", True, complex(1, -2), float("inf"), float("nan")),
             ("y", "r"): np.array([1 + 2j, 3j]), "tiled": np.broadcast_to(reference, (3, 5)),
             "scalar": np.float64(2.0), "system": control.ss([[-1.0]], [[1.0]], [[2.0]], 0)}
    back = cache.freeze(value)
    assert isinstance(back, MappingProxyType)
    assert back["tuple"][:6] == (1, 2.5, None, "x", True, complex(1, -2))
    assert back["tuple"][6] == float("inf") and np.isnan(back["tuple"][7])
    np.testing.assert_array_equal(back[("y", "r")], value[("y", "r")])
    assert back["tiled"].shape == (3, 5) and back["tiled"].strides[0] == 0
    np.testing.assert_array_equal(back["tiled"], value["tiled"])
    assert float(back["scalar"]) == 2.0
    assert float(back["system"].dcgain()) == pytest.approx(2.0)


def test_a_corrupted_entry_is_recomputed_with_one_warning(store):
    rig = data.load()
    first = pipeline.identification(rig)
    [entry] = cache.entries()
    raw = bytearray(entry.path.read_bytes())
    middle = len(raw) // 2
    raw[middle:middle + 8] = b"\x00corrupt"
    entry.path.write_bytes(bytes(raw))
    cache.clear_memory()
    with pytest.warns(cache.CacheWarning) as caught:
        again = pipeline.identification(rig)
    assert len(caught) == 1 and "\n" not in str(caught[0].message)
    assert computed("identification") == 2
    assert again.process_gain_rad_per_A_s == first.process_gain_rad_per_A_s
    cache.clear_memory()
    with warnings.catch_warnings():
        warnings.simplefilter("error", cache.CacheWarning)
        pipeline.identification(rig)  # rewritten: a clean hit


def test_a_truncated_entry_is_recomputed(store):
    rig = data.load()
    pipeline.identification(rig)
    [entry] = cache.entries()
    entry.path.write_bytes(entry.path.read_bytes()[:1000])
    cache.clear_memory()
    with pytest.warns(cache.CacheWarning, match="recomputing the identification stage"):
        pipeline.identification(rig)
    assert computed("identification") == 2


def _slow_stage(root: str, run: str, queue) -> None:
    """A stage computed in another process: sleeps, so that two processes overlap."""
    import os
    import time

    os.environ[cache.DIR_VARIABLE] = root
    os.environ[cache.RUN_VARIABLE] = run

    def compute():
        time.sleep(0.5)
        return {"value": np.arange(1000.0) * 2.0}

    result = cache.cached("slow", compute, data_digest="d" * 64, data_name="test")
    queue.put(float(result["value"].sum()))


def test_two_processes_wanting_one_entry_compute_it_once_and_leave_it_valid(store):
    context = multiprocessing.get_context(START_METHOD)
    queue = context.Queue()
    workers = [context.Process(target=_slow_stage, args=(str(store), "two-processes", queue))
               for _ in range(2)]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join(timeout=120)
    assert [worker.exitcode for worker in workers] == [0, 0]
    assert [queue.get(timeout=10) for _ in workers] == [999000.0, 999000.0]
    assert len(cache.journal("two-processes", store)) == 1
    [entry] = cache.entries(store)
    document, arrays = cache.read_entry(entry.path)
    np.testing.assert_array_equal(cache.decode(document["result"], arrays)["value"],
                                  np.arange(1000.0) * 2.0)


def test_two_writers_of_one_entry_leave_a_valid_one(store):
    context = multiprocessing.get_context(START_METHOD)
    path = store / "stages" / "race" / "entry.npz"
    writers = [context.Process(target=_write_many, args=(str(path), offset))
               for offset in (0.0, 1.0)]
    for writer in writers:
        writer.start()
    for writer in writers:
        writer.join(timeout=120)
    assert [writer.exitcode for writer in writers] == [0, 0]
    document, arrays = cache.read_entry(path)
    value = cache.decode(document["result"], arrays)
    assert value["offset"] in (0.0, 1.0)
    np.testing.assert_array_equal(value["data"], np.full(50000, value["offset"]))
    assert not list(path.parent.glob("*.tmp"))


def _write_many(path: str, offset: float) -> None:
    for _ in range(30):
        structure, arrays = cache.encode({"offset": offset, "data": np.full(50000, offset)})
        cache.write_entry(Path(path), structure, arrays, {"key": {}})


def test_disabled_cache_writes_nothing_and_still_freezes(store, monkeypatch):
    monkeypatch.setenv(cache.SWITCH_VARIABLE, "off")
    found = pipeline.identification(data.load())
    assert not store.exists()
    with pytest.raises(ValueError):
        found.model.covariance[0, 0] = 1.0


def test_the_cache_is_never_written_inside_a_data_folder(rig_folder, monkeypatch):
    monkeypatch.setenv(cache.DIR_VARIABLE, str(rig_folder / "cache"))
    cache.clear_memory()
    with pytest.raises(data.RigDataError, match="inside the data folder"):
        pipeline.identification(data.load(rig_folder))
    assert not (rig_folder / "cache").exists()


def test_compute_seconds_are_kept_with_the_entry(store):
    rig = data.load()
    pipeline.identification(rig)
    seconds = pipeline.compute_seconds(rig, "identification")
    assert 0 < seconds < 60
    cache.clear_memory()
    pipeline.identification(rig)
    assert pipeline.compute_seconds(rig, "identification") == seconds


def test_a_run_records_only_what_it_was_asked_for():
    setup = pipeline.setup(data.load())
    run = simulate.simulate(setup.rig(), setup.force_controller, setup.position_controller,
                            np.full(200, 100.0), np.zeros(200), 1e-3, record=("force",))
    assert run.force_N.shape == (1, 200) and run.current_cmd_A is None
    with pytest.raises(ValueError):
        run.force_N[0, 0] = 1.0
    assert run.time_s.size == 200


def test_an_entry_copied_from_another_key_is_a_miss_with_one_warning(store):
    """The issue's case: a course rig's entry copied over the reference's made identify print
    the course rig's Kp. The key's document is stored in the entry and compared on read."""
    def stage(value: float):
        return lambda: {"value": np.full(3, value)}

    first = cache.cached("copied", stage(1.0), data_digest="a" * 64)
    cache.cached("copied", stage(2.0), data_digest="b" * 64)
    here = cache.entry_path("copied", cache.entry_key("copied", {}, "a" * 64))
    there = cache.entry_path("copied", cache.entry_key("copied", {}, "b" * 64))
    shutil.copyfile(there, here)
    cache.clear_memory()
    with pytest.warns(cache.CacheWarning) as caught:
        again = cache.cached("copied", stage(1.0), data_digest="a" * 64)
    assert len(caught) == 1 and "written for another key" in str(caught[0].message)
    np.testing.assert_array_equal(again["value"], first["value"])
    assert computed("copied") == 3
    cache.clear_memory()
    with warnings.catch_warnings():
        warnings.simplefilter("error", cache.CacheWarning)
        assert cache.cached("copied", stage(9.0), data_digest="a" * 64)["value"][0] == 1.0


def test_a_full_disk_degrades_to_memory_with_one_warning(store, monkeypatch):
    import errno

    def full(*arguments, **keywords):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(cache, "write_entry", full)
    with pytest.warns(cache.CacheWarning) as caught:
        first = cache.cached("full", lambda: {"value": np.ones(2)}, data_digest="c" * 64)
        second = cache.cached("full", lambda: {"value": np.zeros(2)}, data_digest="d" * 64)
    assert len(caught) == 1 and "cannot be written (No space left on device)" in str(
        caught[0].message)
    assert first["value"][0] == 1.0 and second["value"][0] == 0.0
    assert computed("full") == 2 and cache.entries() == []
    assert cache.cached("full", lambda: None, data_digest="c" * 64) is first  # kept in memory


def test_a_read_only_cache_is_still_read(store, monkeypatch):
    """What a read-only cache holds is a hit; only what it lacks is computed in memory."""
    kept = cache.cached("kept", lambda: {"value": np.arange(3.0)}, data_digest="e" * 64)
    cache.clear_memory()

    def refused(path):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(cache, "_locked", refused)
    again = cache.cached("kept", lambda: None, data_digest="e" * 64)
    np.testing.assert_array_equal(again["value"], kept["value"])
    with pytest.warns(cache.CacheWarning, match="Permission denied"):
        cache.cached("kept", lambda: {"value": np.zeros(1)}, data_digest="f" * 64)
    assert cache.statistics.disk["kept"] == 1
