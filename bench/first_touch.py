"""How fast this machine hands a process fresh memory: maps anonymous
memory, touches one byte per 4 KiB page (in C, through a strided slice),
and prints the rate, for 4 KiB pages and for memory marked for transparent
huge pages (MADV_HUGEPAGE, as meshfilter's allocator marks its big
blocks), each three times in a row (the later rounds reuse what the first
one freed).

    python3 bench/first_touch.py [MEGABYTES]     (default 512)

On a virtual machine whose host backs the guest's memory on first touch
(and takes freed memory back), the first round is far slower than the
others: a job's time then depends on what the machine did before it
(docs/performance.md, the big-scan section). Not part of CI.
"""

import mmap
import sys
import time


def touch_rate(size, huge):
    """MB/s of touching `size` bytes of fresh memory once."""
    m = mmap.mmap(-1, size, flags=mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS)
    if huge and hasattr(mmap, "MADV_HUGEPAGE"):
        m.madvise(mmap.MADV_HUGEPAGE)
    view = memoryview(m)
    pages = len(range(0, size, 4096))
    start = time.perf_counter()
    view[::4096] = b"\x01" * pages
    elapsed = time.perf_counter() - start
    view.release()
    m.close()
    return (size >> 20) / elapsed


def main():
    megabytes = int(sys.argv[1]) if len(sys.argv) > 1 else 512
    size = megabytes << 20
    for huge in (False, True):
        rates = [touch_rate(size, huge) for _ in range(3)]
        kind = "huge pages" if huge else "4 KiB pages"
        print(f"{kind:>12}: " + ", ".join(f"{r:.0f} MB/s" for r in rates) + f"  ({megabytes} MB each)")


if __name__ == "__main__":
    main()
