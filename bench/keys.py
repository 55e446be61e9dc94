"""Key-pose suggestion benchmark: greedy forward selection against k-medoids on sequences built
from K known keys (``svgretarget keys``, issue 13).

    python bench/keys.py                 # every case, both methods
    python bench/keys.py --seeds 3 --json out.json

Each case: K keys of one character (a body with limbs, a different pose per key), frames that are
blends of them under a similarity that drifts along the sequence, each frame drawn from its own
start point. Kinds:

* ``path``: the keys visited in turn (key 1 -> 2 -> ... -> 1), linear blends between; the keys
  themselves are frames.
* ``random``: Dirichlet blends (concentration 0.7) of all keys, the keys inserted at random frames.
* ``near``: as ``path``, but no frame is a key: the frames nearest a key are 80/20 blends with its
  neighbours.

Per method and case: keys recovered (chosen frames that are true key frames, of K; ``near``
has none to recover), the mean and 90th percentile of the fit error (RMS relative descriptor
error in %, the capture's multiscale fit) with the chosen keys against the true keys, the
self-retarget chamfer error (frames captured with the chosen keys and replayed on the same keys,
% of the frame's bounding-box diagonal) against the true keys', and seconds. Not part of the
test suite.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from svgretarget.api import capture_retarget  # noqa: E402
from svgretarget.core.contour import orient, resample  # noqa: E402
from svgretarget.core.fourier import descriptors  # noqa: E402
from svgretarget.core.keyposes import SEARCH_FIT, key_descriptors, model_errors, select  # noqa: E402
from svgretarget.core.metrics import chamfer_percent  # noqa: E402
from svgretarget.core.register import align_similarity  # noqa: E402
from svgretarget.testing import blob, limbs_outline  # noqa: E402


def character_keys(k: int, rng, character: str = "limbs") -> list[np.ndarray]:
    """K poses of one character: a body with four limbs, each key moving the limbs' angles and
    lengths (``limbs``), or a blob with a few harmonics changed per key (``blob``)."""
    out = []
    if character == "blob":
        base = [(h, rng.uniform(0.03, 0.08), rng.uniform(0, 2 * np.pi)) for h in (2, 3, 4, 5)]
        for _ in range(k):
            out.append(blob([(h, a + rng.uniform(-0.12, 0.12) / h, p + rng.uniform(-0.6, 0.6)) for h, a, p in base],
                            samples=1024, aspect=rng.uniform(0.75, 1.3)))
        return out
    base = np.array([0.3, 1.9, 3.5, 4.9])
    for _ in range(k):
        angles = base + rng.uniform(-0.4, 0.4, 4)
        lengths = rng.uniform(0.3, 1.0, 4)
        out.append(limbs_outline(angles, lengths, n=1024, width=0.35))
    return out


def sequence(kind: str, keys: list[np.ndarray], frames: int, rng):
    """``(outlines, true key frame indices or None, weights (F, K))``."""
    k = len(keys)
    if kind in ("path", "near"):
        per = max(2, frames // k)
        w = []
        for i in range(k):
            for j in range(per):
                t = j / per
                row = np.zeros(k)
                row[i], row[(i + 1) % k] = 1 - t, t
                w.append(row)
        w = np.array(w)
        truth = [i * per for i in range(k)]
        if kind == "near":
            for j, i in enumerate(truth):
                w[i] = 0.0
                w[i, j], w[i, (j + 1) % k], w[i, (j - 1) % k] = 0.8, 0.1, 0.1
            truth = None
    else:
        w = rng.dirichlet(np.full(k, 0.7), frames)
        truth = sorted(rng.choice(frames, k, replace=False).tolist())
        w[truth] = np.eye(k)
    f = w.shape[0]
    turn = np.cumsum(rng.normal(0, 0.08, f)) + rng.uniform(-np.pi, np.pi)
    size = 80 * np.exp(np.cumsum(rng.normal(0, 0.02, f)))
    move = np.cumsum(rng.normal(0, 3, f) + 1j * rng.normal(0, 3, f)) + 200 + 200j
    outlines = []
    for i in range(f):
        z = size[i] * np.exp(1j * turn[i]) * sum(wi * kz for wi, kz in zip(w[i], keys)) + move[i]
        outlines.append(np.roll(z, int(rng.integers(len(z)))))
    return outlines, truth, w


def frame_desc(outlines, n: int) -> np.ndarray:
    return descriptors(np.array([[resample(orient(z), n)] for z in outlines]))


def aligned(outlines, n: int = 128) -> list[np.ndarray]:
    """Frames as key poses: each moved by the similarity that maps it onto the first
    (:func:`~svgretarget.core.register.align_similarity`, as the ``sample`` stage and
    ``svgretarget keys`` do); the target an artist draws over such a guide is the same
    character moved the same way."""
    s, t = align_similarity(frame_desc(outlines, n)[:, 0])
    return [si * z + ti for si, ti, z in zip(s, t, outlines)]


def self_retarget(keys: list[np.ndarray], outlines) -> float:
    """Mean chamfer error (% of the diagonal) of the frames captured with ``keys`` and replayed
    on the same keys."""
    job = capture_retarget(keys, outlines, keys)
    return float(np.mean([chamfer_percent(list(r), [z]) for r, z in zip(job.result, outlines)]))


METHODS = {"forward": {"method": "greedy", "refine": 0},
           "greedy": {"method": "greedy"},
           "greedy-nonneg": {"method": "greedy", "opts": dataclasses.replace(SEARCH_FIT, lower=0.0)},
           "kmedoids": {"method": "kmedoids"},
           "extremes": {"method": "extremes"}}


def run_case(kind: str, k: int, frames: int, seed: int, character: str = "limbs", n: int = 64,
             report_n: int = 128) -> dict:
    rng = np.random.default_rng(seed)
    keys = character_keys(k, rng, character)
    outlines, truth, _ = sequence(kind, keys, frames, rng)
    search = frame_desc(outlines, n)
    full = frame_desc(outlines, report_n)
    # drawn keys: one orientation already, not aligned
    true_desc = key_descriptors(frame_desc([orient(z) for z in keys], report_n), range(k), align=False)
    true_err = model_errors(full, true_desc)
    true_self = self_retarget(keys, outlines)
    row = {"character": character, "kind": kind, "K": k, "frames": len(outlines), "seed": seed, "truth": truth,
           "true_mean": float(true_err.mean()), "true_p90": float(np.percentile(true_err, 90)),
           "true_self": true_self}
    for method, how in METHODS.items():
        t0 = time.perf_counter()
        chosen = list(select(search, k, **how).keys(k))
        sec = time.perf_counter() - t0
        err = model_errors(full, key_descriptors(full, chosen, align=ALIGN))
        row[method] = {"keys": chosen, "seconds": sec,
                       "recovered": None if truth is None else len(set(chosen) & set(truth)),
                       "mean": float(err.mean()), "p90": float(np.percentile(err, 90)),
                       "self": self_retarget(aligned([outlines[i] for i in chosen]) if ALIGN else
                                             [outlines[i] for i in chosen], outlines)}
    return row


CHARACTERS = ["limbs", "blob"]
ALIGN = True  # frames chosen as keys aligned to the first (--no-align: as before, each in its frame's pose)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=0,
                    help="seeds first-seed .. first-seed + seeds - 1 (2 and up: held out from tuning)")
    ap.add_argument("--methods", help="comma-separated, of: " + ", ".join(METHODS))
    ap.add_argument("--json")
    ap.add_argument("--character", choices=["limbs", "blob"])
    ap.add_argument("--no-align", action="store_true",
                    help="chosen frames used as keys each in its own frame's pose (as before alignment)")
    args = ap.parse_args(argv)
    global CHARACTERS, ALIGN
    ALIGN = not args.no_align
    if not ALIGN:  # the search's own key sets unaligned too, as before (bench only)
        import svgretarget.core.keyposes as kp

        kp.key_descriptors.__defaults__ = (False,)
    if args.methods:
        for m in set(METHODS) - set(args.methods.split(",")):
            del METHODS[m]
    CHARACTERS = [args.character] if args.character else ["limbs", "blob"]
    rows = []
    print("| character | kind | K | F | seed | method | recovered | fit mean % | fit p90 % | true keys mean % | "
          "self-retarget % | true keys self % | ratio | s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for character, kind, k, seed in [(c, kd, k, s) for c in CHARACTERS for kd in ("path", "random", "near")
                                     for k in (3, 4, 6) for s in range(args.first_seed, args.first_seed + args.seeds)]:
        r = run_case(kind, k, 10 * k, seed, character)
        rows.append(r)
        for m in METHODS:
            x = r[m]
            rec = "-" if x["recovered"] is None else f"{x['recovered']}/{k}"
            print(f"| {character} | {kind} | {k} | {r['frames']} | {seed} | {m} | {rec} | {x['mean']:.3f} | "
                  f"{x['p90']:.3f} | {r['true_mean']:.3f} | {x['self']:.3f} | {r['true_self']:.3f} | "
                  f"{x['self'] / r['true_self']:.2f} | {x['seconds']:.2f} |", flush=True)
    print()
    print("| method | keys recovered | mean fit % | mean self-retarget ratio to true keys | worst ratio | "
          "cases within 1.5x | mean s |")
    print("|---|---|---|---|---|---|---|")
    for m in METHODS:
        rec = [(r[m]["recovered"], r["K"]) for r in rows if r["truth"] is not None]
        ratio = np.array([r[m]["self"] / r["true_self"] for r in rows])
        print(f"| {m} | {sum(a for a, _ in rec)}/{sum(b for _, b in rec)} | "
              f"{np.mean([r[m]['mean'] for r in rows]):.3f} | {ratio.mean():.2f} | {ratio.max():.2f} | "
              f"{int((ratio <= 1.5).sum())}/{ratio.size} | {np.mean([r[m]['seconds'] for r in rows]):.2f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
