"""Check a C3D file's structure before ezc3d sees it, and run ezc3d where a crash cannot take us down.

ezc3d hangs on some malformed parameter sections and may crash on others; a hang or a segfault is
worse than an error message. So: (1) the header and the parameter chain are walked here, in Python,
with every offset bounds-checked; (2) ezc3d then runs in a forked child with a time limit, and a child
that dies or overruns becomes a one-line :class:`InputFileError`.
"""

from __future__ import annotations

import multiprocessing as mp
import struct
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from gaitsim.errors import InputFileError

BLOCK = 512
#: Processor byte of the parameter section: Intel, DEC (both little-endian), MIPS (big-endian).
PROCESSORS = {84: "<", 85: "<", 86: ">"}
#: Bytes per element of each parameter data type (-1 char, 1 byte, 2 int16, 4 float32).
TYPE_SIZES = {-1: 1, 1: 1, 2: 2, 4: 4}
LOAD_TIMEOUT_S = 30.0


def check_c3d_structure(path: Path) -> None:
    """Raise :class:`InputFileError` unless the header and parameter section are well formed."""
    data = path.read_bytes()
    if len(data) == 0:
        raise InputFileError("empty file (0 bytes), not a C3D", path)
    if len(data) < BLOCK:
        raise InputFileError(f"truncated C3D: {len(data)} bytes, shorter than the 512-byte header", path)
    first_param_block, key = data[0], data[1]
    if key != 0x50:
        raise InputFileError(f"not a C3D file (header key byte is 0x{key:02x}, expected 0x50)", path)
    start = (first_param_block - 1) * BLOCK
    if first_param_block < 1 or start + 4 > len(data):
        raise InputFileError(f"parameter section (block {first_param_block}) lies outside the file", path)
    n_blocks, processor = data[start + 2], data[start + 3]
    if processor not in PROCESSORS:
        raise InputFileError(f"unknown processor type {processor} in the parameter section", path)
    end = start + n_blocks * BLOCK
    if n_blocks < 1 or end > len(data):
        raise InputFileError(
            f"truncated C3D: parameter section claims {n_blocks} blocks, the file ends at byte {len(data)}",
            path,
        )
    _walk_parameters(data, start + 4, end, PROCESSORS[processor], path)
    order = PROCESSORS[processor]
    (data_block,) = struct.unpack_from(order + "H", data, 16)
    if data_block and (data_block - 1) * BLOCK > len(data):
        raise InputFileError(f"truncated C3D: data section (block {data_block}) starts past the end", path)


def header_frame_count(path: Path) -> int | None:
    """Frames the header announces (words 4–5: first and last frame), before ezc3d adjusts them.

    ezc3d shortens ``last_frame`` to what it could read, so truncation is only visible here.
    """
    with open(path, "rb") as f:
        head = f.read(BLOCK)
        if len(head) < 12:
            return None
        f.seek((head[0] - 1) * BLOCK + 3)
        processor = f.read(1)
    order = PROCESSORS.get(processor[0] if processor else 84, "<")
    first, last = struct.unpack_from(order + "HH", head, 6)
    return last - first + 1 if last >= first else None


def _walk_parameters(data: bytes, pos: int, end: int, order: str, path: Path) -> None:
    """Follow the group/parameter chain; every step must move forward and stay inside the section."""
    seen = 0
    while pos < end:
        n_chars = struct.unpack_from("b", data, pos)[0]
        if n_chars == 0:
            return
        name_len = abs(n_chars)
        entry_id = struct.unpack_from("b", data, pos + 1)[0]
        name_end = pos + 2 + name_len
        if name_end + 2 > end:
            raise InputFileError(f"malformed parameter section: entry at byte {pos} runs past its end", path)
        name = data[pos + 2 : name_end]
        if not all(32 <= c < 127 for c in name):
            raise InputFileError(f"malformed parameter section: unreadable name at byte {pos}", path)
        (offset,) = struct.unpack_from(order + "h", data, name_end)
        if entry_id > 0:
            _check_parameter_body(data, name_end + 2, end, name.decode(), path)
        if offset == 0:
            return
        if offset < 0:
            raise InputFileError(
                f"malformed parameter section: backward offset after {name.decode()!r}", path
            )
        pos = name_end + offset
        seen += 1
        if seen > 100_000:
            raise InputFileError("malformed parameter section: no end found", path)
    if pos > end:
        raise InputFileError("malformed parameter section: an offset points past the section", path)


def _check_parameter_body(data: bytes, pos: int, end: int, name: str, path: Path) -> None:
    if pos + 2 > end:
        raise InputFileError(f"malformed parameter {name!r}: header past the section end", path)
    dtype, n_dims = struct.unpack_from("bB", data, pos)
    if dtype not in TYPE_SIZES:
        raise InputFileError(f"malformed parameter {name!r}: unknown data type {dtype}", path)
    if n_dims > 7 or pos + 2 + n_dims > end:
        raise InputFileError(f"malformed parameter {name!r}: {n_dims} dimensions", path)
    size = TYPE_SIZES[dtype]
    for d in data[pos + 2 : pos + 2 + n_dims]:
        size *= d
    if pos + 2 + n_dims + size > end:
        raise InputFileError(f"malformed parameter {name!r}: its values run past the section end", path)


def _plain(value: Any) -> Any:
    """ezc3d's nested dict with only picklable leaves (drops its internal SWIG handles)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items() if not str(k).startswith("_")}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray | str | int | float | bool | np.generic) or value is None:
        return value
    return None


def _child_load(path: str, conn: Any) -> None:
    try:
        import ezc3d

        conn.send(("ok", _plain(ezc3d.c3d(path, extract_forceplat_data=True))))
    except BaseException as exc:  # reported to the parent as one line
        conn.send(("error", f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"))
    finally:
        conn.close()


def load_c3d_guarded(path: Path, timeout_s: float = LOAD_TIMEOUT_S) -> Any:
    """ezc3d's ``c3d`` object (points, analogs, force platforms), loaded in a child process."""
    check_c3d_structure(path)
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child_load, args=(str(path), child), daemon=True)
    proc.start()
    child.close()
    try:
        if not parent.poll(timeout_s):
            proc.kill()
            proc.join()
            raise InputFileError(
                f"the C3D reader did not finish within {timeout_s:.0f} s: malformed file", path
            )
        try:
            status, payload = parent.recv()
        except EOFError:
            proc.join()
            raise InputFileError(
                f"the C3D reader crashed (exit code {proc.exitcode}): malformed file", path
            ) from None
    finally:
        parent.close()
        proc.join(timeout=5)
    if status == "error":
        if "format is not standard" in payload:
            payload = (
                "the parameter section is inconsistent with the header (ezc3d rejects it as non-standard)"
            )
        raise InputFileError(f"C3D reader: {payload}", path)
    return payload
