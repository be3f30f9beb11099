#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
"""pack2c: turns a mission pack (.sarpack) into a C++ or C source file holding
it as an 8-byte aligned const array (flash on a microcontroller), so that
firmware can pass it to sarrt::init() / sarrt_init() and read it in place.

Usage: tools/pack2c.py [--lang cpp|c] [--header OUT.h --pieces CMD] PACK OUT SYMBOL
  --lang cpp (default)  C++17: alignas(8), extern "C" linkage
  --lang c              C99 or later, warning-free under -std=c99 -pedantic:
                        aligned by _Alignas(8) in C11 and later, else by the
                        GCC/Clang aligned attribute, else a compile error
  --header OUT.h        also write a C header (C and C++) with the mission's
                        memory pieces, for a firmware that sizes its static
                        regions per mission (targets/cortex-m7/h743_memory.cpp):
                          SARRT_MISSION_PACK_BYTES, SARRT_MISSION_PACK_CRC32
                            (the pack the sizes are for: check it at init);
                          SARRT_MISSION_PIECE_<NAME>_BYTES per rt.hpp Piece
                            (STATE, PART_DATA, POSTERIORS, BELIEF_MAP, SCRATCH,
                            FACTOR_VALUES_0, FACTOR_VALUES_1);
                          SARRT_MISSION_SEG0_BYTES (= FACTOR_VALUES_0).
  --pieces CMD          with --header: the command that prints the pieces, as
                        shell words with {pack} for the pack's path, e.g.
                        "build/.../sar-pieces {pack} 471856" (segment 0 of
                        471,856 bytes). Its output: one "<name> <bytes>" line
                        per piece in Piece order, as targets/host's sar-pieces
                        prints them from rt's memory_requirements_split (the
                        sizes are rt's, not recomputed here).
Both define the same C-linkage symbols, so C and C++ code can use either file:
         const unsigned char SYMBOL[];   (8-byte aligned)
         const size_t SYMBOL_len;        (std::size_t in C++)
The output depends only on the pack bytes (no timestamps, no paths), so builds
are reproducible.
"""
import shlex
import struct
import subprocess
import sys
import zlib

PIECES = ["state", "part_data", "posteriors", "belief_map", "scratch", "factor_values_0", "factor_values_1"]


def body(data):
    return "".join(",".join("0x%02x" % b for b in data[i:i + 24]) + ",\n" for i in range(0, len(data), 24))


def cpp_source(data, sym, banner):
    return (banner + "#include <cstddef>\n\n"
            'extern "C" {\n'
            "extern const unsigned char %s[];\n"
            "extern const std::size_t %s_len;\n"
            "alignas(8) const unsigned char %s[%d] = {\n" % (sym, sym, sym, len(data)) + body(data) + "};\n"
            "const std::size_t %s_len = %d;\n"
            "}\n" % (sym, len(data)))


def c_source(data, sym, banner):
    banner = "".join("/* %s */\n" % line[3:] for line in banner.splitlines())
    return (banner + "#include <stddef.h>\n\n"
            "#if defined(__STDC_VERSION__) && __STDC_VERSION__ >= 201112L\n"
            "#define SARRT_PACK_ALIGN8 _Alignas(8)\n"
            "#elif defined(__GNUC__)\n"
            "#define SARRT_PACK_ALIGN8 __attribute__((aligned(8)))\n"
            "#else\n"
            "#error \"pack2c: no way to align the pack to 8 bytes with this compiler\"\n"
            "#endif\n\n"
            "extern const unsigned char %s[];\n"
            "extern const size_t %s_len;\n"
            "SARRT_PACK_ALIGN8 const unsigned char %s[%d] = {\n" % (sym, sym, sym, len(data)) + body(data) + "};\n"
            "const size_t %s_len = %d;\n" % (sym, len(data)))


def pieces_header(pack_path, cmd, total, crc, banner):
    """The mission's piece macros from `cmd`'s output, or None (message on stderr)."""
    argv = [w.replace("{pack}", pack_path) for w in shlex.split(cmd)]
    try:
        out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        sys.stderr.write("pack2c: --pieces %s failed: %s\n" % (cmd, getattr(e, "stderr", "") or e))
        return None
    rows = [line.split() for line in out.splitlines() if line.strip()]
    if [r[0] for r in rows] != PIECES or not all(len(r) == 2 and r[1].isdigit() for r in rows):
        sys.stderr.write("pack2c: --pieces output is not one '<name> <bytes>' line per piece (%s)\n"
                         % " ".join(PIECES))
        return None
    banner = "".join("/* %s */\n" % line[3:] for line in banner.splitlines())
    lines = [banner + "/* The runtime's memory pieces for this pack (rt memory_requirements_split). */",
             "#ifndef SARRT_MISSION_PIECES_H", "#define SARRT_MISSION_PIECES_H",
             "#define SARRT_MISSION_PACK_BYTES %du" % total, "#define SARRT_MISSION_PACK_CRC32 0x%08xu" % crc]
    lines += ["#define SARRT_MISSION_PIECE_%s_BYTES %su" % (n.upper(), b) for n, b in rows]
    lines += ["#define SARRT_MISSION_SEG0_BYTES SARRT_MISSION_PIECE_FACTOR_VALUES_0_BYTES", "#endif", ""]
    return "\n".join(lines)


def write_if_changed(path, text):
    try:
        if open(path).read() == text:
            return  # unchanged: keep the timestamp, avoid a rebuild
    except OSError:
        pass
    open(path, "w").write(text)


def main(argv):
    args = argv[1:]
    lang, header, pieces = "cpp", None, None
    while len(args) >= 2 and args[0] in ("--lang", "--header", "--pieces"):
        if args[0] == "--lang":
            lang = args[1]
        elif args[0] == "--header":
            header = args[1]
        else:
            pieces = args[1]
        args = args[2:]
    if len(args) != 3 or lang not in ("cpp", "c") or (header is None) != (pieces is None):
        sys.stderr.write(__doc__)
        return 2
    pack_path, out_path, sym = args
    if not sym.isidentifier() or not sym.isascii():
        sys.stderr.write("pack2c: %s is not a C identifier\n" % sym)
        return 2
    data = open(pack_path, "rb").read()
    if len(data) < 64 or data[:8] != b"SARPACK\0":
        sys.stderr.write("pack2c: %s is not a sarrt pack\n" % pack_path)
        return 1
    version, _, total, crc = struct.unpack_from("<IIII", data, 8)
    if total != len(data) or (zlib.crc32(data[24:]) & 0xFFFFFFFF) != crc:
        sys.stderr.write("pack2c: %s: size or CRC mismatch\n" % pack_path)
        return 1
    banner = ("// Generated by tools/pack2c.py, do not edit.\n"
              "// sarrt mission pack: format version %d, %d bytes, crc32 0x%08x.\n" % (version, total, crc))
    text = (cpp_source if lang == "cpp" else c_source)(data, sym, banner)
    if header is not None:
        htext = pieces_header(pack_path, pieces, total, crc, banner)
        if htext is None:
            return 1
        write_if_changed(header, htext)
    write_if_changed(out_path, text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
