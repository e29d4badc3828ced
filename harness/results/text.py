"""What ``check`` and ``update`` print: problems as a headline with indented details.

A failing frame or check reads as::

    FAIL    spin/outside_135
            536 pixels differ (> 0); depth differs by 5.77e-01 (> 0.0001)
            differing=536px (0.818%) max_color=245 depth=5.77e-01 rms=11.868 …
            golden  golden/spin/outside_135.png
            actual  harness-out/spin/outside_135.actual.png
            diff    harness-out/spin/outside_135.diff.png

Measured checks judge nothing: they are one table, printed with ``--verbose``
(otherwise a line says how many there are).  The one-line form of a result
(``FrameResult.line()``) stays for the pytest plugin's failure messages.
"""

from __future__ import annotations

from harness.results.model import FAILING, CheckResult, FrameResult, RunResult, Status

INDENT = " " * 8


def problem_lines(result: FrameResult | CheckResult) -> list[str]:
    lines = [f"{result.status.upper():<7} {result.label}"]
    if result.message:
        lines.append(INDENT + result.message)
    explanation = result.explanation if isinstance(result, FrameResult) else None
    if explanation is not None:
        lines.append(INDENT + explanation.text())
    details = []
    gap = result.rotation_gap_deg if isinstance(result, CheckResult) else None
    if gap is not None and isinstance(result, CheckResult) and not result.identical:
        details.append(f"rotation_gap={gap:.4f}deg")
    if result.metrics is not None:
        details.append(result.metrics.summary())
    if details:
        lines.append(INDENT + "  ".join(details))
    lines += [f"{INDENT}{k:<12} {v}" for k, v in result.evidence.paths().items()]
    if isinstance(result, FrameResult) and result.accept_command:
        lines.append(f"{INDENT}accept with: {result.accept_command}")
    return lines


def report_lines(run: RunResult, *, verbose: bool = False, quiet: bool = False) -> list[str]:
    """Errors, failures and notes per scene, then the measured checks (``quiet``: failures only)."""
    lines: list[str] = []
    measured: list[CheckResult] = []
    for scene in run.scenes:
        if scene.error:
            lines.append(f"ERROR   {scene.scene}: {scene.error}")
        for frame in scene.frames:
            if frame.status in FAILING and frame.message != scene.error:
                lines += problem_lines(frame)
        for check in scene.checks:
            if check.status in FAILING:
                lines += problem_lines(check)
            elif check.status == Status.MEASURED:
                measured.append(check)
        if not quiet:
            lines += [f"NOTE    {scene.scene}: {note}" for note in scene.notes]
    if quiet:
        return lines
    if measured and verbose:
        lines += measured_table(measured)
    elif measured:
        lines.append(f"{len(measured)} measured checks (not judged): shown with --verbose")
    return lines


def measured_table(checks: list[CheckResult]) -> list[str]:
    rows = [
        (
            f"{c.scene}: {c.first} ~ {c.second}",
            "" if c.rotation_gap_deg is None else f"{c.rotation_gap_deg:.2f}",
            "" if c.metrics is None else f"{c.metrics.differing_fraction * 100:.2f}",
            "" if c.metrics is None else f"{c.metrics.ssim:.4f}",
        )
        for c in checks
    ]
    header = ("measured", "gap°", "differ%", "ssim")
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(4)]
    return [
        "  ".join(
            cell.ljust(w) if i == 0 else cell.rjust(w)
            for i, (cell, w) in enumerate(zip(row, widths, strict=True))
        )
        for row in [header, *rows]
    ]
