"""Quaternion throughput against scipy's Rotation, N = 10⁶, in one run.

    .venv/bin/python benchmarks/bench_quaternion.py [--n N] [--repeat R]

Prints the best of R runs of each operation for both libraries and the ratio
scipy / harness (above 1 means harness is faster).  Goal: every ratio ≥ 1 and
compose ≥ 5.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from harness.geometry.quaternion import Quaternion, slerp


def best_of(repeat: int, work: Callable[[], object]) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    raw = rng.normal(size=(2, args.n, 4))
    raw /= np.linalg.norm(raw, axis=-1, keepdims=True)
    qa, qb = Quaternion(raw[0]), Quaternion(raw[1])
    ra = Rotation.from_quat(raw[0], scalar_first=True)
    rb = Rotation.from_quat(raw[1], scalar_first=True)
    vectors = rng.normal(size=(args.n, 3))
    matrices = qa.to_matrix()
    ex, ey, ez = qa.to_euler()
    zxy = np.stack([ez, ex, ey], axis=-1)
    t = rng.uniform(size=args.n)

    rows: list[tuple[str, Callable[[], object], Callable[[], object]]] = [
        ("compose", lambda: qa * qb, lambda: ra * rb),
        ("rotate vectors", lambda: qa.rotate(vectors), lambda: ra.apply(vectors)),
        ("to matrix", qa.to_matrix, ra.as_matrix),
        (
            "from matrix",
            lambda: Quaternion.from_matrix(matrices),
            lambda: Rotation.from_matrix(matrices),
        ),
        ("to Euler (ZXY)", qa.to_euler, lambda: ra.as_euler("zxy", degrees=True)),
        (
            "from Euler (ZXY)",
            lambda: Quaternion.from_euler(ex, ey, ez),
            lambda: Rotation.from_euler("zxy", zxy, degrees=True),
        ),
        (
            "slerp (pairwise)",
            lambda: slerp(qa, qb, t),
            lambda: ra * Rotation.from_rotvec(t[:, None] * (ra.inv() * rb).as_rotvec()),
        ),
    ]
    print(f"N = {args.n:,}, best of {args.repeat}")
    print(f"{'operation':<20}{'harness ms':>12}{'scipy ms':>12}{'scipy/harness':>15}")
    for name, ours, theirs in rows:
        mine, scipy_time = best_of(args.repeat, ours), best_of(args.repeat, theirs)
        print(f"{name:<20}{mine * 1e3:>12.1f}{scipy_time * 1e3:>12.1f}{scipy_time / mine:>14.2f}x")


if __name__ == "__main__":
    main()
