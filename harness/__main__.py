"""``python -m harness``: the same as the ``harness`` command, and hints say so."""

from harness.cli import run_as_process
from harness.run.invocation import python_m_harness

run_as_process(python_m_harness())
