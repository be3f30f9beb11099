// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Link trap check (m7_link_trap_ram): more .bss than the 1 MiB RAM budget must fail the link.
namespace {
volatile unsigned char g_big[1100 * 1024];
}
int main() { return g_big[12345]; }
