"""Compare two image files the way OpenImageIO's idiff does, and exit with a status.

Pixels are compared as floats in [0, 1].  A pixel fails when some channel
differs by more than --fail; the images match when at most --failpercent
percent of the pixels fail.  With -o, a diff image (|A − B| × --scale) is written.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from harness.errors import ImageFileError, UsageError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("first", type=Path, metavar="A")
    parser.add_argument("second", type=Path, metavar="B")
    parser.add_argument("-o", "--output", type=Path, metavar="DIFF", help="write a diff image")
    parser.add_argument(
        "--fail",
        type=float,
        default=1e-6,
        help="per-channel failure threshold (idiff -fail; default 1e-6)",
    )
    parser.add_argument(
        "--warn", type=float, default=1e-6, help="per-channel warning threshold (idiff -warn)"
    )
    parser.add_argument(
        "--failpercent",
        type=float,
        default=0.0,
        help="percent of pixels allowed to fail (idiff -failpercent)",
    )
    parser.add_argument(
        "--scale", type=float, default=20.0, help="diff image multiplier (idiff -scale; default 20)"
    )


def run(args: argparse.Namespace) -> int:
    import OpenImageIO as oiio

    images = []
    for path in (args.first, args.second):
        if not path.is_file():
            raise ImageFileError(f"{path}: no such file")
        image = oiio.ImageBuf(str(path))
        if image.has_error or not image.read():
            raise ImageFileError(f"{path}: cannot be read as an image: {image.geterror()}")
        images.append(image)
    a, b = images
    sa, sb = a.spec(), b.spec()
    if (sa.width, sa.height, sa.nchannels) != (sb.width, sb.height, sb.nchannels):
        print(
            f"diff: {args.first} is {sa.width}x{sa.height}x{sa.nchannels}, "
            f"{args.second} is {sb.width}x{sb.height}x{sb.nchannels}: FAILURE"
        )
        return 1
    if not 0 <= args.failpercent <= 100:
        raise UsageError(f"--failpercent {args.failpercent}: expected 0-100")
    result = oiio.ImageBufAlgo.compare(a, b, args.fail, args.warn)
    pixels = sa.width * sa.height
    failed_percent = 100.0 * result.nfail / pixels
    print(f"Comparing {args.first} and {args.second}")
    print(f"  Mean error = {result.meanerror:.6g}")
    print(f"  RMS error = {result.rms_error:.6g}")
    print(f"  Peak SNR = {result.PSNR:.6g}")
    print(f"  Max error  = {result.maxerror:.6g} @ ({result.maxx}, {result.maxy})")
    print(f"  {result.nwarn} pixels ({100.0 * result.nwarn / pixels:.3g}%) over {args.warn:g}")
    print(f"  {result.nfail} pixels ({failed_percent:.3g}%) over {args.fail:g}")
    if args.output is not None:
        difference = oiio.ImageBufAlgo.absdiff(a, b)
        difference = oiio.ImageBufAlgo.mul(difference, args.scale)
        if not difference.write(str(args.output)):
            raise ImageFileError(f"{args.output}: cannot write diff image: {difference.geterror()}")
        print(f"  diff image: {args.output}")
    passed = failed_percent <= args.failpercent
    print("PASS" if passed else "FAILURE")
    return 0 if passed else 1
