"""Memory the machine has, and the share a factorization may take (one home for that rule)."""
from __future__ import annotations

#: a factorization may take this fraction of the memory available when it starts
MEMORY_FRACTION = 0.7


def peak_memory_mb() -> float:
    """This process's peak resident memory so far (``ru_maxrss``), in MB."""
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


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


#: peak bytes of a pd-sa solve per stored entry of the bond-only operator: everything the solve holds (the
#: bond-only operator in float32 BSR while the hierarchy's finest level is built, then the matrix-free operator's
#: bond coefficients (since 2026-12-25 stored once per distinct point: KBs, so this is now conservative), the
#: grid, the hierarchy, CG's vectors). Measured on the seed's plate, whole, out of plane
#: (2026-12-25, docs/performance.md "Memory a point"): 2.98 GiB at 1000 x 1000 points (331 M entries, 9.7 B),
#: 1.02 GiB at 500 x 500 one change earlier (13.2 B, the interpreter's 0.12 GiB included). It was 16 B (14.3-16.0 measured) with
#: the float64 operator assembled in CSR and converted to BSR (issue 30), 22 B before issue 17's changes.
PD_SA_BYTES_PER_ENTRY = 11.0
#: bytes per stored entry of an assembled K (a float64 value and an int32 column index)
MATRIX_BYTES_PER_ENTRY = 12.0


def estimate_solve_bytes(bond_entries: int, *, matrix_entries: int = 0) -> float:
    """Peak memory of a solve: the pd-sa figure from the bond-only operator's entries, plus an assembled K's
    (``matrix_entries``, 0 when K is applied matrix-free)."""
    return PD_SA_BYTES_PER_ENTRY * bond_entries + MATRIX_BYTES_PER_ENTRY * matrix_entries


def check_fits(need: float, what: str, remedy: str) -> None:
    """Refuse (SolverError: the command line exits with 3) before allocating when ``need`` bytes exceed the
    memory available now: one line with the estimate, what is available and the remedy."""
    from ..errors import SolverError

    have = available_memory_bytes()
    if need > have:
        raise SolverError(f"{what} needs about {need / 2**30:.1f} GiB and {have / 2**30:.1f} GiB are available: "
                          f"{remedy}")
