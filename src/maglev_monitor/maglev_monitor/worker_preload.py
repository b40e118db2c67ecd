"""Imported once by the forkserver that forks the monitor's DN workers (see ``rolling.prepare_workers``).

Importing it loads the DN code and its compiled loops, so every worker forked
afterwards has them in memory from its first instruction on.
"""

from maglev_monitor.dn import compile_kernels

compile_kernels()
