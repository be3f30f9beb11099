#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""qemu_resets.py SOCKET JOURNAL_ADDR POINTS SEED

Drives resets of the Cortex-M7 node through QEMU's monitor (HMP on a unix
socket): it watches the node's flash journal (targets/cortex-m7/flash_journal.hpp:
64-byte slots from JOURNAL_ADDR + 2048) with `xp`, and when the number of
programmed slots reaches each of POINTS (comma-separated, non-decreasing;
a repeated point resets again during the replay) waits a random 0-400 ms
(random.Random(SEED)) and sends `system_reset`. Slots are counted once the
header ('SFJ1') is there. Prints one line per reset.
Ends when the points are done or QEMU has gone (the mission ended)."""
import random
import socket
import sys
import time

SLOTS_AT, SLOT = 2048, 64


def main():
    path, base, points, seed = sys.argv[1], int(sys.argv[2], 16), [int(p) for p in sys.argv[3].split(",")], int(sys.argv[4])
    rng = random.Random(seed)
    deadline = time.time() + 120
    s = None
    while s is None:
        try:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            s.connect(path)
        except OSError:
            s = None
            if time.time() > deadline:
                print("qemu_resets: no monitor at", path)
                return 1
            time.sleep(0.05)
    buf = b""

    def prompt():
        nonlocal buf
        while b"(qemu) " not in buf:
            d = s.recv(4096)
            if not d:
                raise EOFError
            buf += d
        out, buf = buf.split(b"(qemu) ", 1)
        return out.decode(errors="replace")

    def cmd(c):
        s.sendall(c.encode() + b"\n")
        return prompt()

    try:
        prompt()
        # Slots count only once the node has formatted the sector (a cold
        # start finds it zeroed, which is not "programmed").
        while cmd("xp /1wx 0x%x" % base).strip().split()[-1].lower() != "0x314a4653":
            time.sleep(0.02)
        used, done = 0, 0
        for target in points:
            while used < target:
                out = cmd("xp /1wx 0x%x" % (base + SLOTS_AT + SLOT * used))
                word = out.strip().split()[-1] if out.strip() else "0xffffffff"
                if word.lower() != "0xffffffff":
                    used += 1
                else:
                    time.sleep(0.02)
            delay = rng.uniform(0.0, 0.4)
            time.sleep(delay)
            cmd("system_reset")
            done += 1
            print("qemu_resets: reset %d after %d journal slots (+%.0f ms)" % (done, used, delay * 1000), flush=True)
    except (EOFError, OSError):
        print("qemu_resets: QEMU gone (the mission ended)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
