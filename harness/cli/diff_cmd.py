"""Compare two image files the way OpenImageIO's idiff does, and exit with a status.

Thresholds are in levels of 255, the unit of check's color_threshold:
a pixel is over --fail when one of its channels differs by more than that many
levels (in an 8-bit image a level is one code value; in a float image it is
1/255 of 1.0).  The verdict is idiff's: FAILURE when more than --failpercent
percent of the pixels are over --fail, else WARNING when more than
--warnpercent percent are over --warn, else PASS.  The exit status is the
harness's, the same for every command: 0 PASS or WARNING, 1 FAILURE (images of
different sizes included), 2 a file cannot be read or an argument is out of
range.  (idiff itself exits 1 for WARNING, 2 for FAILURE, 3 for different
sizes and 4 for an unreadable file.)  With -o, a diff image |A − B| × --scale
is written.
"""

from __future__ import annotations

import argparse
import math
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING

from harness.errors import ImageFileError, UsageError
from harness.exit_codes import EXIT_FAILED, EXIT_OK

if TYPE_CHECKING:
    from OpenImageIO import ImageBuf

#: Full scale in levels: a difference of 1.0 in OpenImageIO's float units.
LEVELS = 255


class Verdict(StrEnum):
    PASS = "PASS"
    WARNING = "WARNING"
    FAILURE = "FAILURE"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("first", type=Path, metavar="A")
    parser.add_argument("second", type=Path, metavar="B")
    parser.add_argument("-o", "--output", type=Path, metavar="DIFF", help="write a diff image")
    parser.add_argument(
        "--fail",
        type=float,
        default=0.0,
        metavar="LEVELS",
        help="a pixel fails when a channel differs by more than LEVELS of 255, as check's "
        "color_threshold counts (idiff -fail, there in 0-1; default 0: any difference)",
    )
    parser.add_argument(
        "--warn",
        type=float,
        default=0.0,
        metavar="LEVELS",
        help="a pixel warns when a channel differs by more than LEVELS of 255 (idiff -warn; "
        "default 0)",
    )
    parser.add_argument(
        "--failpercent",
        type=float,
        default=0.0,
        metavar="PERCENT",
        help="FAILURE only when more than PERCENT of the pixels fail (idiff -failpercent; "
        "default 0)",
    )
    parser.add_argument(
        "--warnpercent",
        type=float,
        default=0.0,
        metavar="PERCENT",
        help="WARNING only when more than PERCENT of the pixels warn (idiff -warnpercent; "
        "default 0)",
    )
    parser.add_argument(
        "--scale", type=float, default=20.0, help="diff image multiplier (idiff -scale; default 20)"
    )


def run(args: argparse.Namespace) -> int:
    for option, value, top in (
        ("--fail", args.fail, LEVELS),
        ("--warn", args.warn, LEVELS),
        ("--failpercent", args.failpercent, 100),
        ("--warnpercent", args.warnpercent, 100),
    ):
        if not 0 <= value <= top:
            raise UsageError(f"{option} {value:g}: expected 0-{top}")
    a, b = _read(args.first), _read(args.second)
    print(f"Comparing {args.first} and {args.second}")
    sa, sb = a.spec(), b.spec()
    if (sa.width, sa.height, sa.nchannels) != (sb.width, sb.height, sb.nchannels):
        print(
            f"  sizes differ: {args.first} is {sa.width}x{sa.height}x{sa.nchannels}, "
            f"{args.second} is {sb.width}x{sb.height}x{sb.nchannels}"
        )
        print(Verdict.FAILURE)
        return EXIT_FAILED
    verdict = _compare(a, b, args)
    print(verdict)
    return EXIT_FAILED if verdict == Verdict.FAILURE else EXIT_OK


def _read(path: Path) -> ImageBuf:
    import OpenImageIO as oiio

    from harness.files.image_files import MAX_SIDE, check_image_file

    check_image_file(path)  # no FIFO, no device, nothing past the size cap, no LFS pointer
    image = oiio.ImageBuf(str(path))  # lazy: the header is read first, then checked
    spec = image.spec()
    if not image.has_error and max(spec.width, spec.height) > MAX_SIDE:
        raise ImageFileError(
            f"{path}: declares {spec.width}x{spec.height} pixels; at most {MAX_SIDE}x{MAX_SIDE} "
            "are read"
        )
    if image.has_error or not image.read():
        raise ImageFileError(f"{path}: cannot be read as an image: {image.geterror()}")
    return image


def _compare(a: ImageBuf, b: ImageBuf, args: argparse.Namespace) -> Verdict:
    """Print idiff's statistics, in levels, and return the verdict; write -o if asked."""
    import OpenImageIO as oiio

    eight_bit = a.spec().format == oiio.UINT8 and b.spec().format == oiio.UINT8
    result = oiio.ImageBufAlgo.compare(
        a, b, _threshold(args.fail, eight_bit), _threshold(args.warn, eight_bit)
    )
    pixels = a.spec().width * a.spec().height
    print(f"  Mean error = {result.meanerror * LEVELS:.6g} levels")
    print(f"  RMS error = {result.rms_error * LEVELS:.6g} levels")
    print(f"  Peak SNR = {result.PSNR:.6g} dB")
    where = f" @ ({result.maxx}, {result.maxy})" if result.maxerror else ""
    print(f"  Max error = {result.maxerror * LEVELS:.6g} levels{where}")
    over = {"--warn": (args.warn, result.nwarn), "--fail": (args.fail, result.nfail)}
    if args.warn == args.fail:  # one count, said once
        over = {"--warn, --fail": over["--fail"]}
    for options, (levels, count) in over.items():
        print(
            f"  {count} pixels ({100.0 * count / pixels:.3g}%) over {levels:g} levels ({options})"
        )
    if args.output is not None:
        difference = oiio.ImageBufAlgo.mul(oiio.ImageBufAlgo.absdiff(a, b), args.scale)
        if not difference.write(str(args.output)):
            raise ImageFileError(f"{args.output}: cannot write diff image: {difference.geterror()}")
        print(f"  diff image: {args.output}")
    if result.nfail > args.failpercent / 100.0 * pixels:
        return Verdict.FAILURE
    if result.nwarn > args.warnpercent / 100.0 * pixels:
        return Verdict.WARNING
    return Verdict.PASS


def _threshold(levels: float, eight_bit: bool) -> float:
    """OpenImageIO's threshold (a difference in 0-1) for "more than ``levels`` levels".

    Two 8-bit images differ by whole levels, so there the threshold sits half
    a level above the last level allowed: exact, whatever the rounding of
    the conversion to float.
    """
    if eight_bit:
        return (math.floor(levels) + 0.5) / LEVELS
    return levels / LEVELS
