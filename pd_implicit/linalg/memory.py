"""Memory the machine has, and the share a factorization may take (one home for that rule)."""
from __future__ import annotations

#: a factorization may take this fraction of the memory available when it starts
MEMORY_FRACTION = 0.7


def available_memory_bytes() -> int:
    """``MemAvailable`` of ``/proc/meminfo`` (Linux); unbounded where it cannot be read."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    return 1 << 62


def memory_budget() -> float:
    """Bytes a new factorization may take: :data:`MEMORY_FRACTION` of the available memory."""
    return MEMORY_FRACTION * available_memory_bytes()
