"""``python -m harness``: the same as the ``harness`` command, and hints say so."""

import sys

from harness.cli import main
from harness.invocation import python_m_harness

sys.exit(main(program=python_m_harness()))
