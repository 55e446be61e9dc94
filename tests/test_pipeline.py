import dataclasses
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
