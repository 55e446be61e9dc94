"""Run the README's "From Python" snippet as written, on outlines of the hop example's kind.

.ci/run calls it from the repository root with the package installed (not editable)."""

import re
import sys

import numpy as np

import svgretarget
from svgretarget.testing import blob_scenario

text = open("README.md", encoding="utf-8").read()
block = re.search(r"## From Python\s+```python\n(.*?)```", text, re.S)
if not block:
    sys.exit("README.md: no python block under '## From Python'")
sc = blob_scenario(keys=3, frames=12, seed=0)
env = {"source_key_outlines": sc.source_keys, "frame_outlines": [f.outline for f in sc.frames],
       "target_key_outlines": sc.target_keys}
exec(compile(block.group(1), "README.md (From Python)", "exec"), env)
result = env["job"].result
assert isinstance(result, np.ndarray) and result.shape[0] == len(env["frame_outlines"]), result.shape
print(f"README 'From Python': ok ({result.shape[0]} frames) with {svgretarget.__file__}")
