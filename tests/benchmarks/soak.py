"""Soak test: long runs of the pose estimator and of the set-point sampler, watching resident
memory and the reproducibility of the results.

* Estimator: the bundled bearing frame, with a different (seeded) depth noise each frame so no
  two inputs are equal, through the demo's PoseEstimator, ``--frames`` times (default 10,000).
  Every ``--check-every`` frames the same frame is estimated again with a detector using 1 and
  2 threads: the three poses must be identical to the bit.
* Matcher: LINEMOD matching alone on the same frames, ``--match-frames`` times; the matches
  of a repeated input must not change.
* Sampler: the demo's pick-and-place sequence sampled at ``--points`` times in chunks of one
  million (default 1e8 in total); each chunk's checksum must equal the first pass's over the
  same times.

Resident memory (RSS) is sampled along the way; after the warm-up (the first 10 %) it must stay
within 5 % of its value at the end of the warm-up. Prints the curve and the time per frame and
per million set-points; exit status 1 if memory grew or a result changed.

Run: ``.venv/bin/python tests/benchmarks/soak.py [--frames 10000] [--points 1e8]``
"""

from __future__ import annotations

import argparse
import hashlib
import os
import sys
import time

import numpy as np

import posemotion as pm
from posemotion.app import bearing, demo

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * PAGE / 2**20


class MemoryCurve:
    """RSS samples against a step counter; ``grew`` compares the rest with the end of the warm-up."""

    def __init__(self, total: int, points: int = 20):
        self.total, self.every = total, max(1, total // points)
        self.samples: list[tuple[int, float]] = []

    def sample(self, step: int) -> None:
        if step % self.every == 0 or step == self.total:
            self.samples.append((step, rss_mb()))

    def _after_warmup(self) -> list[float]:
        return [mb for step, mb in self.samples if step > self.total // 10]

    def growth(self) -> float:
        """Relative change of resident memory after the warm-up: the median of the last third of
        the samples against the median of the first third. A leak is a trend; the allocator
        handing a large buffer back and forth makes RSS oscillate, which the medians ignore."""
        late = self._after_warmup()
        if len(late) < 3:
            return 0.0
        third = len(late) // 3
        return float(np.median(late[-third:]) / np.median(late[:third]) - 1.0)

    def summary(self) -> str:
        lo, hi = self.spread()
        return f"  RSS growth after warm-up: {100 * self.growth():+.2f} % (range {lo:.1f}-{hi:.1f} MB)\n"

    def spread(self) -> tuple[float, float]:
        late = self._after_warmup() or [mb for _, mb in self.samples]
        return min(late), max(late)

    def table(self, label: str) -> str:
        lines = [f"{label:>12} {'RSS MB':>8}"]
        lines += [f"{step:>12} {mb:>8.1f}" for step, mb in self.samples]
        return "\n".join(lines)


def noisy_depth(depth: np.ndarray, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    noise = rng.normal(0.0, 2.0, depth.shape)
    out = np.where(depth > 0, np.clip(depth + noise, 1, 65535), 0)
    return out.astype(np.uint16)


def same_poses(a, b) -> bool:
    """The same hypotheses to the bit: count, poses and scores."""
    return len(a) == len(b) and all(
        np.array_equal(x.T_cam_obj, y.T_cam_obj) and x.score == y.score for x, y in zip(a, b)
    )


def soak_estimator(frames: int, check_every: int, cache_dir: str | None) -> tuple[bool, str]:
    frame = pm.datasets.BearingFrame()
    det, mesh = bearing.train_bearing_detector(cache_dir)
    det.num_threads = 2
    est = bearing.bearing_estimator(det, mesh)
    det1 = det.copy()
    det1.num_threads = 1
    est1 = bearing.bearing_estimator(det1, mesh)
    curve = MemoryCurve(frames)
    mismatches, found, t0 = 0, 0, time.perf_counter()
    for i in range(1, frames + 1):
        depth = noisy_depth(frame.depth, i)
        hyps = est.estimate(frame.color, depth, frame.K, refine=True)
        found += bool(hyps)
        if i % check_every == 0:
            again = est.estimate(frame.color, depth, frame.K, refine=True)
            single = est1.estimate(frame.color, depth, frame.K, refine=True)
            if not (same_poses(hyps, again) and same_poses(hyps, single)):
                mismatches += 1
        curve.sample(i)
    per_frame_ms = 1e3 * (time.perf_counter() - t0) / frames
    checks = frames // check_every
    report = (
        f"estimator: {frames} frames, {1e0 * found / frames:.1%} with a pose, {per_frame_ms:.1f} ms per frame "
        f"(including {checks} re-checks of 2 more estimates each)\n"
        f"  identical across repeats and 1 vs 2 threads: {checks - mismatches}/{checks} checks\n"
        + curve.summary()
        + curve.table("frame")
    )
    return mismatches == 0 and curve.growth() <= 0.05, report


def soak_matcher(frames: int, cache_dir: str | None) -> tuple[bool, str]:
    """LINEMOD matching alone (the C++ hot path with its per-thread scratch memory), many frames."""
    frame = pm.datasets.BearingFrame()
    det, _ = bearing.train_bearing_detector(cache_dir)
    det.num_threads = 2
    curve = MemoryCurve(frames)
    reference, changed, t0 = None, 0, time.perf_counter()
    for i in range(1, frames + 1):
        depth = noisy_depth(frame.depth, i % 7)
        matches = det.match(frame.color, depth=depth, K=frame.K, threshold=80.0)
        key = [(m.template_id, m.x, m.y, m.similarity) for m in matches]
        if i <= 7:
            reference = (reference or {}) | {i % 7: key}
        elif reference is not None and key != reference[i % 7]:
            changed += 1
        curve.sample(i)
    per_frame_ms = 1e3 * (time.perf_counter() - t0) / frames
    report = (
        f"matcher: {frames} frames, {per_frame_ms:.1f} ms per frame\n"
        f"  matches identical to the first pass over the same input: {frames - 7 - changed}/{max(frames - 7, 0)}\n"
        + curve.summary()
        + curve.table("frame")
    )
    return changed == 0 and curve.growth() <= 0.05, report


def soak_sampler(points: int, chunk: int = 1_000_000) -> tuple[bool, str]:
    frame = pm.datasets.BearingFrame()
    mesh = pm.Mesh.load(frame.model_path, scale=0.001)
    seq = demo.plan_demo_task(frame.T_cam_obj, mesh, demo.demo_camera_mounting(frame)).build()
    chunks = max(1, points // chunk)
    rate = chunk / seq.duration  # one chunk covers the whole sequence, at a rate that gives `chunk` times
    t = seq.start_time + np.arange(chunk) / rate
    curve = MemoryCurve(chunks)
    first, changed, t0 = None, 0, time.perf_counter()
    for c in range(1, chunks + 1):
        H, twist, acc, jerk = seq.sample(t)
        digest = hashlib.sha256(H.tobytes() + twist.tobytes() + acc.tobytes() + jerk.tobytes()).hexdigest()
        first = first or digest
        changed += digest != first
        del H, twist, acc, jerk
        curve.sample(c)
    per_million_ms = 1e3 * (time.perf_counter() - t0) / (chunks * chunk / 1e6)
    report = (
        f"sampler: {chunks * chunk:.3g} set-points in {chunks} chunks, {per_million_ms:.0f} ms per million\n"
        f"  chunks identical to the first: {chunks - changed}/{chunks}\n" + curve.summary() + curve.table("chunk")
    )
    return changed == 0 and curve.growth() <= 0.05, report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=10_000, help="estimator frames")
    ap.add_argument("--match-frames", type=int, default=10_000, help="frames of matching alone")
    ap.add_argument("--check-every", type=int, default=100)
    ap.add_argument("--points", type=float, default=1e8)
    ap.add_argument("--cache-dir", default=None, help="template cache (default: the demo's)")
    args = ap.parse_args(argv)
    print(f"posemotion {pm.__version__}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
    ok = True
    if args.frames > 0:
        good, text = soak_estimator(args.frames, max(1, min(args.check_every, args.frames)), args.cache_dir)
        print(text, flush=True)
        ok &= good
    if args.match_frames > 0:
        good, text = soak_matcher(args.match_frames, args.cache_dir)
        print(text, flush=True)
        ok &= good
    if args.points > 0:
        good, text = soak_sampler(int(args.points))
        print(text, flush=True)
        ok &= good
    print("soak: ok" if ok else "soak: FAILED (memory grew or results changed)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
