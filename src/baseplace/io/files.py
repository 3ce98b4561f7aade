"""Writing files atomically (the one writer lives with the studies, whose sweeps stream to disk)."""

from ..study.files import atomic_save_npz_blocks, atomic_write_bytes, atomic_write_text

__all__ = ["atomic_save_npz_blocks", "atomic_write_bytes", "atomic_write_text"]
