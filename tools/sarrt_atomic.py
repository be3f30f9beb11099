# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""Atomic outputs for the Python tools (the pattern of the C++ host tools,
precompute/include/sarrt_host/atomic_file.hpp): write a temporary file in
the destination's directory, flush it to disk, rename it over the
destination, so that a failure leaves the previous file intact. A
destination that exists and is not a regular file (/dev/stdout, a FIFO) is
written in place."""
import os
import stat


def _special(path):
    try:
        return not stat.S_ISREG(os.stat(path).st_mode)
    except FileNotFoundError:
        return False


def write_atomically(path, produce, mode="wb"):
    """produce(f) writes to the open temporary file f (opened with `mode`)."""
    path = os.fspath(path)
    if _special(path):
        with open(path, mode) as f:
            produce(f)
        return
    tmp = f"{path}.tmp.{os.getpid()}"
    try:
        with open(tmp, mode) as f:
            produce(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_text(path, text):
    write_atomically(path, lambda f: f.write(text), mode="w")


def savefig(fig, path, **kw):
    """fig.savefig(path, **kw), atomically; the format from path's extension."""
    fmt = kw.pop("format", None) or os.path.splitext(os.fspath(path))[1].lstrip(".") or "png"
    write_atomically(path, lambda f: fig.savefig(f, format=fmt, **kw))
