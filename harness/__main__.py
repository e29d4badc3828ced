"""``python -m harness``: the same as the ``harness`` command, and hints say so."""

from harness.cli import end_process, main
from harness.invocation import python_m_harness

end_process(main(program=python_m_harness()))
