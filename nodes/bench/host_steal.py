"""CPU time the hypervisor took from this VM ("steal" in /proc/stat), summed over all vCPUs.

A vCPU the host does not run is a stall no guest setting can prevent: on this Firecracker VM the
real-time loops' late wake-ups of ~4 ms (one host scheduler tick) come with steal time, and come
more often the busier the guest is. The benches report it beside their timing figures.
"""
from __future__ import annotations

import os
from pathlib import Path

PROC_STAT = Path("/proc/stat")


def steal_ms(proc_stat: Path = PROC_STAT) -> float:
    """Steal time since boot [ms] (NaN where the kernel does not report it)."""
    try:
        for line in proc_stat.read_text().splitlines():
            fields = line.split()
            if fields and fields[0] == "cpu":
                if len(fields) < 9:
                    return float("nan")
                return int(fields[8]) * 1000.0 / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError):
        return float("nan")
    return float("nan")
