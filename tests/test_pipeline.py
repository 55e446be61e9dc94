import dataclasses
import os
import textwrap

import pytest

from svgretarget.errors import StageError
from svgretarget.pipeline import StageRegistry, validate_stage


def test_builtin_stages_come_from_entry_points():
    reg = StageRegistry.installed()
    for name in ("load", "sample", "register", "fourier", "bbox", "nearest", "single", "multiscale",
                 "retarget", "write"):
        assert name in reg.names()
        assert reg.get(name).name == name
        assert reg.origin(name).startswith("svgretarget ")


def test_module_class_stage_is_loaded_and_validated(tmp_path, monkeypatch):
    (tmp_path / "myplug.py").write_text(textwrap.dedent("""
        import dataclasses
        from dataclasses import dataclass

        @dataclass(frozen=True)
        class Cfg:
            gain: float = 1.0

        class Good:
            name = "good"
            Config = Cfg
            requires = ("fit",)
            provides = ("fit",)
            def __init__(self, config):
                self.config = config
            def __call__(self, job):
                return job

        class Bad:
            name = "bad"
            Config = dict
            requires = ("nonsense",)
            provides = ()
            def __call__(self):
                return None
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = StageRegistry.installed()
    assert reg.get("myplug:Good").name == "good"
    with pytest.raises(StageError) as info:
        reg.get("myplug:Bad")
    msg = str(info.value)
    assert "myplug:Bad" in msg and "Config" in msg and "nonsense" in msg and "__call__" in msg
    with pytest.raises(StageError, match="no module named 'nope'"):
        reg.get("nope:X")
    with pytest.raises(StageError, match="has no 'Missing'"):
        reg.get("myplug:Missing")


def test_config_must_be_frozen_with_defaults():
    @dataclasses.dataclass
    class Loose:
        x: int

    class S:
        name = "s"
        Config = Loose
        requires = ()
        provides = ()

        def __call__(self, job):
            return job

    with pytest.raises(StageError, match="frozen"):
        validate_stage(S, "stage 's'")


def _many_frames(hop, copies: int, bad_first: int = 0) -> None:
    """hop's 24 frames ``copies`` times over (as many.svg), the first ``bad_first`` of them drawn
    as a straight line (unusable)."""
    import re

    text = (hop / "source_frames.svg").read_text()
    head, rest = text.split("\n", 2)[0:2], text.split("\n", 2)[2]
    layers = re.findall(r"  <g .*?</g>\n", rest[: rest.rindex("</svg>")], flags=re.S) * copies
    for i in range(bad_first):
        layers[i] = re.sub(r' d="[^"]*"', ' d="M0,0 L10,10 L20,20 Z"', layers[i])
    (hop / "many.svg").write_text("\n".join(head) + "\n" + "".join(layers) + "</svg>\n")


def _job(hop, out: str, **extra):
    from svgretarget.config import parse_job

    data = {"source": {"keys": "source_keys.svg", "frames": "many.svg"}, "target": {"keys": "target_keys.svg"},
            "output": {"frames": f"{out}/frames", "animation": f"{out}/anim.svg", "layered": f"{out}/layers.svg",
                       "motion": f"{out}/motion.json"}}
    return dataclasses.replace(parse_job(data, str(hop), "test"), **extra)


def _tree(folder):
    import os

    return {os.path.relpath(os.path.join(d, f), folder): open(os.path.join(d, f), "rb").read()
            for d, _, files in os.walk(folder) for f in files if not f.startswith(".svgretarget-manifest")}


@pytest.mark.same_bytes
def test_batches_give_the_bytes_of_one_pass(hop):
    # 288 frames: batches of 128 (three, the last short) against every stage on the whole job
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 12)
    whole = run_from(Job(spec=_job(hop, "whole")), batch=0)
    batched = run_from(Job(spec=_job(hop, "batched")), batch=128)
    a, b = _tree(hop / "whole"), _tree(hop / "batched")
    assert len(a) == 288 + 3 and a.keys() == b.keys()
    assert all(a[k] == b[k] for k in a)
    assert batched.frame_numbers == whole.frame_numbers == tuple(range(1, 289))
    # with a writer at the end, the frames' arrays are not kept; the motion is
    assert batched.result_desc is None and whole.result_desc is None
    assert batched.fit.weights.shape[0] == 288
    assert dict(batched.log).keys() == dict(whole.log).keys()


@pytest.mark.parametrize("coretype", ["Haswell", "Sandybridge", "SkylakeX"])
def test_batches_give_the_bytes_of_one_pass_with_each_openblas_kernel_set(coretype, root, tmp_path):
    # OpenBLAS picks its kernels for the CPU when it loads: the test above, in a process forced
    # to each set (with Haswell's, BLAS products of many frames once differed in the last bits)
    import subprocess
    import sys

    env = {**os.environ, "OPENBLAS_CORETYPE": coretype}
    probe = subprocess.run([sys.executable, "-c", "import numpy, threadpoolctl; a = numpy.ones((64, 64)); a @ a; "
                            "print(*[i.get('architecture') for i in threadpoolctl.threadpool_info()])"],
                           env=env, capture_output=True, text=True)
    if probe.returncode != 0:  # SkylakeX's kernels need AVX-512: elsewhere an illegal instruction
        pytest.skip(f"this CPU cannot run OpenBLAS's {coretype} kernels")
    if coretype.lower() not in probe.stdout.lower():
        pytest.skip(f"numpy's BLAS is not an OpenBLAS that takes OPENBLAS_CORETYPE ({probe.stdout.strip()})")
    test = f"{os.path.relpath(__file__, root)}::test_batches_give_the_bytes_of_one_pass"
    res = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--basetemp={tmp_path}",
                          test], cwd=root, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-2000:]


@pytest.mark.same_bytes
def test_path_data_formatted_with_knots_that_changed_after_it_is_formatted_again(hop, monkeypatch):
    # a batch's path data is formatted where it was computed, from the knots planned so far; a
    # later batch that needs more knots makes it stale, and the frames are written as one pass
    # writes them
    import re

    import svgretarget.stages.write as sio
    from svgretarget.config import parse_job
    from svgretarget.pipeline import Job, run_from

    text = (hop / "source_frames.svg").read_text()
    head, rest = text.split("\n", 2)[0:2], text.split("\n", 2)[2]
    layers = re.findall(r"  <g .*?</g>\n", rest[: rest.rindex("</svg>")], flags=re.S)
    # the first batch holds three poses only; the later ones every pose
    order = [i % 3 for i in range(128)] + list(range(24)) * 6
    (hop / "many.svg").write_text("\n".join(head) + "\n" + "".join(layers[i] for i in order) + "</svg>\n")
    used = []
    formatted = sio._Pending.formatted
    monkeypatch.setattr(sio._Pending, "formatted",
                        lambda self, *a: used.append(formatted(self, *a) is not None) or formatted(self, *a))
    trees = {}
    for out, batch, tolerance in (("whole", 0, 0.005), ("batched", 128, 0.005), ("kept", 128, 0.1)):
        data = {"source": {"keys": "source_keys.svg", "frames": "many.svg"}, "target": {"keys": "target_keys.svg"},
                "output": {"frames": f"{out}/frames", "animation": f"{out}/anim.svg"},
                "pipeline": ["load", "sample", "register", "fourier", "multiscale", "retarget",
                             {"use": "write", "with": {"tolerance": tolerance}}]}
        used.clear()
        run_from(Job(spec=parse_job(data, str(hop), "test")), batch=batch)
        trees[out] = (_tree(hop / out), list(used))
    assert trees["batched"][1] == [False] * 3  # the first batch's knots did not last
    assert trees["kept"][1] == [True] * 3  # at the default tolerance they did
    a, b = trees["whole"][0], trees["batched"][0]
    assert len(a) == len(order) + 1 and a.keys() == b.keys() and all(a[k] == b[k] for k in a)


def test_a_batch_of_bad_frames_only_is_skipped_and_the_rest_written(hop):
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 6, bad_first=130)  # batch 1 all bad, batch 2 partly
    job = run_from(Job(spec=_job(hop, "out", skip_bad_frames=True)), batch=128)
    assert len(job.skipped) == 130 and all("one line" in why for _, why in job.skipped)
    assert job.frame_numbers == tuple(range(131, 145))
    names = sorted(p.name for p in (hop / "out" / "frames").iterdir() if p.name.startswith("frame-"))
    assert names[0] == "frame-0131.svg" and len(names) == 14


def test_no_usable_frame_in_any_batch_is_an_error(hop):
    from svgretarget.errors import NoUsableFrames
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 6, bad_first=144)
    with pytest.raises(NoUsableFrames, match="no usable frames"):
        run_from(Job(spec=_job(hop, "out", skip_bad_frames=True)), batch=128)
    assert not (hop / "out").exists()


@pytest.mark.same_bytes
def test_workers_spread_batches_with_the_same_bytes(hop):
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 12)
    run_from(Job(spec=_job(hop, "one")), batch=128)
    job = run_from(Job(spec=_job(hop, "two", workers=2)), batch=128)
    a, b = _tree(hop / "one"), _tree(hop / "two")
    assert a.keys() == b.keys() and all(a[k] == b[k] for k in a)
    assert job.fit.weights.shape[0] == 288


def test_a_write_that_stops_half_way_keeps_what_it_wrote(hop, monkeypatch):
    # the frames written before a failure are in the manifest: the next run replaces them
    # without --force, and a file svgretarget did not write is still refused
    import svgretarget.stages.write as sio
    from svgretarget.errors import InputError
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 1)
    real = sio.atomic_write
    calls = []

    def failing(path, text, *seal):
        calls.append(path)
        if len(calls) == 10:
            raise InputError(f"{path}: cannot write: disk full")
        return real(path, text, *seal)

    monkeypatch.setattr(sio, "atomic_write", failing)
    with pytest.raises(InputError, match="disk full"):
        run_from(Job(spec=_job(hop, "out")))
    monkeypatch.setattr(sio, "atomic_write", real)
    import json

    frames = hop / "out" / "frames"
    on_disk = {p.name for p in frames.glob("frame-*.svg")}
    listed = set(json.loads((frames / ".svgretarget-manifest.json").read_text())["files"])
    assert "frame-0010.svg" not in on_disk and on_disk == listed and len(on_disk) < 24
    (frames / "frame-0010.svg").write_text("mine")  # where the failed write was: now the user's
    with pytest.raises(InputError, match="frame-0010.svg"):
        run_from(Job(spec=_job(hop, "out")))
    (frames / "frame-0010.svg").unlink()
    job = run_from(Job(spec=_job(hop, "out")))
    assert len(list(frames.glob("frame-*.svg"))) == 24 and job.written


def test_a_bad_frame_in_a_worker_is_the_same_error(hop):
    from svgretarget.errors import InputError
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 12, bad_first=200)
    with pytest.raises(InputError, match="layer 'frame 01'.*one line"):
        run_from(Job(spec=_job(hop, "out", workers=2)), batch=128)
    assert not (hop / "out").exists()


def test_a_third_party_sink_gets_batches_and_a_whole_stage_gets_every_frame(hop):
    # the streaming protocol as a plugin sees it: a stage without `streams` runs on the joined
    # job; a sink's begin / add / finish get the batches in order, then the motion of all
    from dataclasses import dataclass

    from svgretarget.config import StageSpec
    from svgretarget.pipeline import Job, run_from

    @dataclass(frozen=True)
    class Cfg:
        pass

    seen = {"whole": [], "batches": [], "finish": None}

    class Whole:
        name, Config, requires, provides = "whole", Cfg, ("fit",), ("fit",)

        def __init__(self, config):
            pass

        def __call__(self, job):
            seen["whole"].append(job.fit.weights.shape[0])
            return job

    class Counter:
        name, Config, requires, provides = "counter", Cfg, ("result_desc", "fit"), ("written",)

        def __init__(self, config):
            pass

        def __call__(self, job):
            raise AssertionError("a sink after streaming stages takes batches")

        def begin(self, job):
            return []

        def add(self, state, batch):
            state.append(batch.frame_numbers)
            seen["batches"].append(batch.result_desc.shape[0])

        def finish(self, state, job):
            seen["finish"] = (sum(state, ()), job.fit.weights.shape[0], job.result_desc)
            return job

    _many_frames(hop, 12)
    reg = StageRegistry.installed()
    entries = {n: reg.get(n) for n in reg.names()}
    entries.update(whole=Whole, counter=Counter)
    spec = _job(hop, "out")
    names = ["load", "sample", "register", "fourier", "multiscale", "whole", "retarget", "counter"]
    spec = dataclasses.replace(spec, pipeline=tuple(StageSpec(n, Cfg() if n in ("whole", "counter") else
                                                              next(s.config for s in spec.pipeline if s.use == n))
                                                    for n in names))
    job = run_from(Job(spec=spec), StageRegistry(entries), batch=128)
    assert seen["whole"] == [288]
    assert seen["batches"] == [128, 128, 32]
    numbers, rows, result_desc = seen["finish"]
    assert numbers == tuple(range(1, 289)) and rows == 288 and result_desc is None
    assert job.frame_numbers == numbers


@pytest.mark.same_bytes
def test_a_long_motion_applied_in_batches_gives_the_bytes_of_the_run(hop):
    from svgretarget.api import apply
    from svgretarget.config import OutputSpec
    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 12)
    run_from(Job(spec=_job(hop, "run")), batch=128)
    out = hop / "applied"
    apply(str(hop / "run" / "motion.json"), str(hop / "target_keys.svg"),
          OutputSpec(frames=str(out / "frames"), animation=str(out / "anim.svg"), layered=str(out / "layers.svg")))
    a, b = _tree(hop / "run"), _tree(out)
    del a["motion.json"]
    assert a.keys() == b.keys() and len(a) == 288 + 2
    assert all(a[k] == b[k] for k in a)


def _fake_distribution(folder, name, stages):
    """An installed distribution (a ``.dist-info`` folder) exporting ``stages`` {name: value}."""
    info = folder / f"{name.replace('-', '_')}-1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[svgretarget.stages]\n" + "".join(f"{k} = {v}\n" for k, v in stages.items()))


def test_two_distributions_exporting_one_stage_name_are_refused_naming_both(tmp_path, monkeypatch):
    _fake_distribution(tmp_path, "blur-one", {"blur": "blur_one:Blur"})
    _fake_distribution(tmp_path, "blur-two", {"blur": "blur_two:Blur", "sharpen": "blur_two:Sharpen"})
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(StageError) as info:
        StageRegistry.installed()
    msg = str(info.value)
    assert "'blur'" in msg and "blur-one 1.0" in msg and "blur-two 1.0" in msg
    assert "blur_one:Blur" in msg and "blur_two:Blur" in msg and "sharpen" not in msg


def test_one_distribution_found_twice_on_the_path_is_no_clash(tmp_path, monkeypatch):
    _fake_distribution(tmp_path / "a", "blur-one", {"blur": "blur_one:Blur"})
    _fake_distribution(tmp_path / "b", "blur_one", {"blur": "blur_one:Blur"})
    monkeypatch.syspath_prepend(str(tmp_path / "a"))
    monkeypatch.syspath_prepend(str(tmp_path / "b"))
    assert "blur" in StageRegistry.installed().names()


def test_digests_use_the_registry_the_caller_passed_in(hop):
    # a weights stage registered in code, not installed: the digests must plan with the caller's
    # registry (they asked the installed one and said "unknown stage 'mine'")
    from svgretarget.config import parse_job
    from svgretarget.pipeline import Job, run
    from svgretarget.outputs import capture_digest_of
    from svgretarget.stages.write import Write

    installed = StageRegistry.installed()

    class Mine(installed.get("multiscale")):
        name = "mine"

    registry = StageRegistry({**{n: installed.get(n) for n in installed.names()}, "mine": Mine})
    data = {"source": {"keys": "source_keys.svg", "frames": "source_frames.svg"},
            "target": {"keys": "target_keys.svg"}, "output": {"animation": "out/anim.svg"},
            "pipeline": ["load", "sample", "register", "fourier", "mine", "retarget", "write"]}
    spec = parse_job(data, str(hop), "test", registry)
    builtin = parse_job({**data, "pipeline": [s if s != "mine" else "multiscale" for s in data["pipeline"]]},
                        str(hop), "test")
    job = run(spec, registry)  # the write stage's digest
    assert job.written == (str(hop / "out" / "anim.svg"),)
    write = Write(spec.pipeline[-1].config)
    assert write.digest(Job(spec=spec)) in (hop / "out" / "anim.svg").read_text()
    assert write.digest(Job(spec=spec)) == write.digest(Job(spec=spec), registry)
    digest = capture_digest_of(spec, registry)
    assert digest.startswith("sha256:") and digest == capture_digest_of(spec)  # the spec's own stages
    assert digest != capture_digest_of(builtin)  # the stage's name counts


def test_batches_bring_their_neighbours_frames_as_context():
    # frames stream through a window: each batch holds up to 16 frames either side of its own
    from svgretarget.pipeline import Job, drop_context, frame_batches

    job = Job(spec=None, frames=tuple(range(300)))
    parts = list(frame_batches(job, True, 128, 16))
    assert [(p.frame_offset, p.context, p.frames[0], p.frames[-1]) for p in parts] == [
        (0, (0, 16), 0, 143), (112, (16, 16), 112, 271), (240, (16, 0), 240, 299)]
    own = [drop_context(p) for p in parts]
    assert sum((p.frames for p in own), ()) == job.frames
    assert [p.frame_offset for p in own] == [0, 128, 256] and all(p.context == (0, 0) for p in own)
    assert [p.frames for p in frame_batches(job, True, 128, 0)] == [p.frames for p in own]


def test_tracking_windows_follow_frame_numbers_not_batches():
    # the same chunk windows from a whole job and from a batch with context: the same company
    import numpy as np

    from svgretarget.pipeline import Job
    from svgretarget.stages.capture import tracking_windows

    numbers = tuple(n for n in range(1, 301) if n not in (5, 140))  # two frames skipped
    whole = Job(spec=None, frames=tuple(range(300)), frame_numbers=numbers, frame_desc=np.zeros((298, 1, 4)))
    win = tracking_windows(whole, 16)
    chunks = [[numbers[i] for i in range(w.start, w.stop)][c] for w, c in win]
    assert [(c[0], c[-1]) for c in chunks] == [(1, 128), (129, 256), (257, 300)]
    assert [(numbers[w.start], numbers[w.stop - 1]) for w, _ in win] == [(1, 144), (113, 272), (241, 300)]
    # the second batch (frames 129-256 and 16 either side) gives its chunk the same window
    part_numbers = tuple(n for n in numbers if 113 <= n <= 272)
    part = Job(spec=None, frames=tuple(range(112, 272)), frame_offset=112, context=(16, 16),
               frame_numbers=part_numbers, frame_desc=np.zeros((len(part_numbers), 1, 4)))
    (w, c), = tracking_windows(part, 16)
    assert [part_numbers[i] for i in range(w.start, w.stop)] == [numbers[i] for i in range(win[1][0].start, win[1][0].stop)]
    assert [part_numbers[i] for i in range(w.start, w.stop)][c] == chunks[1]


def _write_stage():
    return StageRegistry.installed().get("write")


class _Counting(_write_stage()):
    """The write stage, its prepare() marked with the batch it saw (module level: workers get it
    through pickling)."""

    name = "counting"
    seen: list = []

    def prepare(self, job):
        from threadpoolctl import threadpool_info

        blas = max((i["num_threads"] for i in threadpool_info()), default=1)
        return (job.frame_offset, len(job.frames), os.getpid(), blas), super().prepare(job)

    def add(self, state, job):
        mark, inner = job.prepared
        type(self).seen.append(mark)
        super().add(state, dataclasses.replace(job, prepared=inner))


class _Failing(_write_stage()):
    name = "failing"

    def prepare(self, job):
        raise ValueError("no room")


@pytest.mark.parametrize("workers", [1, 2])
def test_a_sinks_prepare_runs_with_the_batch_and_its_failure_names_the_stage(hop, workers):
    # prepare() runs where the batch was computed (a worker with two, with one BLAS thread);
    # what it gives reaches add() as job.prepared, and an error in it is one StageError naming
    # the stage
    from svgretarget.config import parse_job
    from svgretarget.pipeline import Job, run_from

    installed = StageRegistry.installed()
    _many_frames(hop, 12)
    registry = StageRegistry({**{n: installed.get(n) for n in installed.names()}, "counting": _Counting,
                              "failing": _Failing})
    data = {"source": {"keys": "source_keys.svg", "frames": "many.svg"}, "target": {"keys": "target_keys.svg"},
            "output": {"animation": "out/anim.svg"},
            "pipeline": ["load", "sample", "register", "fourier", "multiscale", "retarget", "counting"]}
    _Counting.seen = []
    spec = dataclasses.replace(parse_job(data, str(hop), "test", registry), workers=workers)
    run_from(Job(spec=spec), registry, batch=128)
    assert [m[:2] for m in _Counting.seen] == [(start, min(128, 288 - start)) for start in range(0, 288, 128)]
    assert all((m[2] == os.getpid()) == (workers == 1) for m in _Counting.seen)
    assert all(m[3] == 1 for m in _Counting.seen)  # one BLAS thread, in this process or a worker
    data["pipeline"][-1] = "failing"
    spec = dataclasses.replace(parse_job(data, str(hop), "test", registry), workers=workers, force=True)
    with pytest.raises(StageError, match="stage 'failing' failed: ValueError: no room"):
        run_from(Job(spec=spec), registry, batch=128)


def test_a_folder_of_frame_files_in_workers_draws_what_the_layered_file_draws(hop):
    # files are read with deferred parts too: sampled in the workers, the same path data out
    import re

    from svgretarget.pipeline import Job, run_from

    _many_frames(hop, 12)
    text = (hop / "many.svg").read_text()
    head = text[: text.index(">", text.index("<svg")) + 1]
    folder = hop / "files"
    folder.mkdir()
    for i, layer in enumerate(re.findall(r"  <g .*?</g>\n", text, flags=re.S)):
        layer = layer.replace('style="display:none"', "")  # a hidden layer is a pose; a hidden group is not
        (folder / f"f{i + 1:03d}.svg").write_text(head + layer + "</svg>\n")
    run_from(Job(spec=_job(hop, "layered")), batch=128)
    spec = _job(hop, "folder", workers=2)
    spec = dataclasses.replace(spec, source=dataclasses.replace(spec.source, frames=str(folder)))
    run_from(Job(spec=spec), batch=128)
    paths = lambda out: [re.findall(r' d="([^"]*)"', p.read_text())  # noqa: E731
                         for p in sorted((hop / out / "frames").glob("frame-*.svg"))]
    a, b = paths("layered"), paths("folder")
    assert len(a) == len(b) == 288 and a == b
