import pytest

from svgretarget.config import load_job, parse_job
from svgretarget.errors import ConfigError

BASE = {"source": {"keys": "k.svg", "frames": "f.svg"}, "target": {"keys": "t.svg"},
        "output": {"frames": "out"}}


def _job(**over):
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()}
    data.update(over)
    return data


def _problems(data):
    with pytest.raises(ConfigError) as info:
        parse_job(data, "/base")
    return info.value.problems


def test_defaults_and_relative_paths():
    job = parse_job(_job(), "/base")
    assert job.source.keys == "/base/k.svg" and job.output.frames == "/base/out"
    assert [s.use for s in job.pipeline] == ["load", "sample", "register", "fourier", "multiscale",
                                             "retarget", "write"]
    assert job.output.fps == 12.0
    job = parse_job(_job(source={"keys": "/abs/k.svg", "frames": "f/*.svg"}), "/base")
    assert job.source.keys == "/abs/k.svg" and job.source.frames == "/base/f/*.svg"


def test_wrong_type_names_its_yaml_path():
    pipe = ["load", "sample", "register", {"use": "multiscale", "with": {"J": "two"}}]
    assert "pipeline[3].with.J: expected an integer or null >= 1, got 'two'" in _problems(_job(pipeline=pipe))


def test_every_problem_is_collected_with_hints():
    probs = _problems(_job(source={"keys": "k.svg", "frame": "f.svg"}, outptu={},
                           pipeline=["load", {"use": "multiscal"}, {"use": "sample", "with": {"samples": 2}}]))
    text = "\n".join(probs)
    assert "source.frame: unknown key (did you mean 'frames'?)" in text
    assert "source.frames: required key is missing" in text
    assert "outptu: unknown key (did you mean 'output'?)" in text
    assert "pipeline[1].use: unknown stage 'multiscal'; did you mean 'multiscale'?" in text
    assert "installed: bbox, fourier" in text
    assert "pipeline[2].with.samples: expected an integer >= 8, got 2" in text


def test_stage_order_is_checked_before_running():
    probs = _problems(_job(pipeline=["load", "fourier", "write"]))
    assert any(p.startswith("pipeline[1].use: stage 'fourier' needs source_desc") for p in probs)


def test_nothing_to_write():
    assert any("nothing to write" in p for p in _problems(_job(output={})))


def test_yaml_syntax_error_has_line_and_column(tmp_path):
    f = tmp_path / "job.yaml"
    f.write_text("source:\n  keys: [a\n")
    with pytest.raises(ConfigError, match=r"line \d+, column \d+") as info:
        load_job(str(f))
    assert str(f) in str(info.value)


def test_config_reference_is_current(root):
    from svgretarget.config import reference_markdown

    with open(f"{root}/docs/config.md") as fh:
        assert fh.read() == reference_markdown(), "run: svgretarget stages --markdown > docs/config.md"
