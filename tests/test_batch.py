"""``svgretarget batch`` against a real cluster: a scheduler and two worker processes started
here on 127.0.0.1 (``dask scheduler``, ``dask worker --nworkers 2 --nthreads 1``)."""

import importlib.util
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest
from typer.testing import CliRunner

from svgretarget import batch as b
from svgretarget.cli import app

runner = CliRunner()
needs_dask = pytest.mark.skipif(importlib.util.find_spec("distributed") is None,
                                reason="needs the dask extra: pip install '.[dask]'")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster():
    """``(address, client)`` of a scheduler and two single-threaded worker processes."""
    from distributed import Client

    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "dask"]
    procs = []
    try:
        # own process groups, so that teardown ends the nannies and the workers they started
        procs.append(subprocess.Popen(dask + ["scheduler", "--host", "127.0.0.1", "--port", str(port),
                                              "--no-dashboard"], start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen(dask + ["worker", addr, "--nworkers", "2", "--nthreads", "1",
                                              "--no-dashboard"], start_new_session=True,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        client = Client(addr, timeout=30)
        client.wait_for_workers(2, timeout=30)
        yield addr, client
        client.close()
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in reversed(procs):
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(10)


def _jobs(tmp_path, root, hop_module, names, frames=12):
    """Copies of examples/hop with ``frames`` frames, one folder per name."""
    from svgretarget.testing import bezier_path_data, layered_svg

    text = layered_svg([(f"frame {i + 1:02d}", [("body", bezier_path_data(z))])
                        for i, z in enumerate(hop_module.frames(frames))])
    out = []
    for name in names:
        dst = tmp_path / name
        shutil.copytree(os.path.join(root, "examples", "hop"), dst, ignore=shutil.ignore_patterns("out", "*.py"))
        (dst / "source_frames.svg").write_text(text)
        out.append(dst)
    return out


def _tree(folder):
    """``{relative path: bytes}`` of every file under ``folder``."""
    return {os.path.relpath(os.path.join(d, f), folder): open(os.path.join(d, f), "rb").read()
            for d, _, files in os.walk(folder) for f in files}


@needs_dask
def test_three_jobs_one_broken(cluster, tmp_path, root, hop_module):
    addr, _ = cluster
    good1, bad, good2, ref = _jobs(tmp_path, root, hop_module, ["good1", "bad", "good2", "ref"])
    (bad / "source_frames.svg").write_text("<svg")  # valid job, broken input: fails when it runs
    report = tmp_path / "report.json"
    res = runner.invoke(app, ["batch", str(good1 / "job.yaml"), str(bad / "job.yaml"), str(good2 / "job.yaml"),
                              "--scheduler", addr, "--report", str(report)])
    assert res.exit_code == 1, res.output
    errors = [line for line in res.output.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and errors[0].startswith(f"error: {bad / 'job.yaml'}: ") and "malformed XML" in errors[0]
    assert "3 jobs: 2 done, 1 failed" in res.output
    rows = json.loads(report.read_text())["jobs"]
    assert [r["status"] for r in rows] == ["done", "failed", "done"]
    assert rows[0]["frames"] == 12 and rows[0]["seconds"] > 0 and rows[0]["error"] is None
    assert "malformed XML" in rows[1]["error"]
    # the same bytes as `run`, manifests included
    assert runner.invoke(app, ["run", "-q", str(ref / "job.yaml")]).exit_code == 0
    want = _tree(ref / "out")
    assert len(want) == 12 + 3  # frames, animation, two manifests
    assert _tree(good1 / "out") == want and _tree(good2 / "out") == want
    assert not (bad / "out").exists()


@needs_dask
def test_config_errors_stop_the_batch_before_it_starts(cluster, tmp_path, root, hop_module):
    addr, _ = cluster
    good, bad1, bad2 = _jobs(tmp_path, root, hop_module, ["good", "bad1", "bad2"])
    (bad1 / "job.yaml").write_text((bad1 / "job.yaml").read_text().replace("fps: 12", "fps: fast"))
    (bad2 / "job.yaml").write_text((bad2 / "job.yaml").read_text().replace("  - register\n", "  - regster\n"))
    res = runner.invoke(app, ["batch", str(good / "job.yaml"), str(bad1 / "job.yaml"), str(bad2 / "job.yaml"),
                              "--scheduler", addr])
    assert res.exit_code == 1
    assert f"error: {bad1 / 'job.yaml'}: output.fps: expected a number" in res.output
    assert f"error: {bad2 / 'job.yaml'}: pipeline[2].use:" in res.output
    assert str(good / "job.yaml") not in res.output
    assert not (good / "out").exists()  # nothing ran


@needs_dask
def test_killing_a_worker_mid_batch_loses_no_job(cluster, tmp_path, root, hop_module):
    addr, client = cluster
    folders = _jobs(tmp_path, root, hop_module, [f"job{i}" for i in range(6)], frames=48)
    jobs = b.collect([str(f / "job.yaml") for f in folders])
    killed = []

    def kill_one(result):
        # the worker that just finished a job has just been given the next one: kill it mid-job
        if killed or result.pid is None:
            return
        for _ in range(50):
            busy = client.processing()
            if busy.get(result.worker):
                break
            time.sleep(0.02)
        killed.append((result.worker, list(busy.get(result.worker, ()))))
        os.kill(result.pid, signal.SIGKILL)

    results = b.run_batch(jobs, addr, on_result=kill_one)
    assert killed and killed[0][1], "no job was running on the killed worker"
    assert [r.status for r in results] == ["done"] * 6, [r.error for r in results]
    assert all(r.frames == 48 for r in results)
    assert all(len(os.listdir(f / "out" / "frames")) == 49 for f in folders)
    client.wait_for_workers(2, timeout=30)  # the nanny restarts it, for the other tests


@needs_dask
def test_resume_runs_nothing_the_second_time(cluster, tmp_path, root, hop_module):
    addr, _ = cluster
    folders = _jobs(tmp_path, root, hop_module, ["a", "b"])
    args = ["batch", *(str(f / "job.yaml") for f in folders), "--scheduler", addr, "--resume", "-q"]
    assert runner.invoke(app, args + ["--report", str(tmp_path / "r1.json")]).exit_code == 0
    before = {p: os.stat(os.path.join(folders[0] / "out", p)).st_mtime_ns for p in _tree(folders[0] / "out")}
    res = runner.invoke(app, args + ["--report", str(tmp_path / "r2.json")])
    assert res.exit_code == 0 and res.output == ""
    assert [r["status"] for r in json.loads((tmp_path / "r1.json").read_text())["jobs"]] == ["done"] * 2
    assert [r["status"] for r in json.loads((tmp_path / "r2.json").read_text())["jobs"]] == ["skipped"] * 2
    assert {p: os.stat(os.path.join(folders[0] / "out", p)).st_mtime_ns for p in before} == before
    # a frame changed by hand, or a changed input, is not complete and unchanged: that job runs again
    (folders[1] / "target_keys.svg").write_text((folders[1] / "target_keys.svg").read_text() + "\n")
    runner.invoke(app, args + ["--report", str(tmp_path / "r3.json")])
    assert [r["status"] for r in json.loads((tmp_path / "r3.json").read_text())["jobs"]] == ["skipped", "done"]


@needs_dask
def test_motions_times_targets_match_apply(cluster, tmp_path, root, hop_module):
    addr, _ = cluster
    (hop,) = _jobs(tmp_path, root, hop_module, ["hop"])
    (tmp_path / "motions").mkdir()
    (tmp_path / "cast").mkdir()
    assert runner.invoke(app, ["capture", "-q", str(hop / "job.yaml"), "-o", str(tmp_path / "motions/m.json")]
                         ).exit_code == 0
    for name in ("ghost", "ghost2"):
        shutil.copy(hop / "target_keys.svg", tmp_path / "cast" / f"{name}.svg")
    res = runner.invoke(app, ["batch", "--motions", str(tmp_path / "motions/*.json"), "--targets",
                              str(tmp_path / "cast/*.svg"), "-o", str(tmp_path / "OUT"), "--scheduler", addr])
    assert res.exit_code == 0, res.output
    assert runner.invoke(app, ["apply", "-q", str(tmp_path / "motions/m.json"), str(tmp_path / "cast/ghost.svg"),
                               "-o", str(tmp_path / "ref")]).exit_code == 0
    want = _tree(tmp_path / "ref")
    assert _tree(tmp_path / "OUT/m/ghost") == want and _tree(tmp_path / "OUT/m/ghost2") == want


def test_batch_file_and_globs(tmp_path, root, hop_module):
    folders = _jobs(tmp_path, root, hop_module, ["a", "b"])
    (tmp_path / "batch.yaml").write_text("jobs: [a/job.yaml, 'b/*.yaml']\n")
    jobs = b.collect([str(tmp_path / "batch.yaml")])
    assert [j.job_file for j in jobs] == [str(folders[0] / "job.yaml"), str(folders[1] / "job.yaml")]
    assert [j.job_file for j in b.collect([str(tmp_path / "*/job.yaml")])] == [j.job_file for j in jobs]
    with pytest.raises(b.ConfigError, match="no job files match"):
        b.collect([str(tmp_path / "nothing/*.yaml")])
    # two jobs writing one place are refused before anything runs
    with pytest.raises(b.ConfigError, match="as .* does"):
        b.validate(b.collect([str(folders[0] / "job.yaml"), str(folders[0] / "job.yaml")]))


def test_an_output_the_workers_cannot_reach_is_named(tmp_path):
    reach = b.Reach("j.yaml", (str(tmp_path / "gone.svg"),), ((str(tmp_path), str(tmp_path / ".probe")),))
    lines = b.preflight([reach])
    assert any(f"{tmp_path / 'gone.svg'} is not reachable" in line for line in lines)
    assert any(f"output folder {tmp_path} is not the client's folder" in line for line in lines)


def test_without_dask_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    res = runner.invoke(app, ["batch", "job.yaml"])
    assert res.exit_code == 1
    assert res.output.strip() == "error: svgretarget batch needs Dask distributed: pip install 'svgretarget[dask]'"
