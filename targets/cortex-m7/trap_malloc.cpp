// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// Link trap check (m7_link_trap_malloc): referencing malloc must fail the link.
#include <cstdlib>
int main() {
  void* volatile p = std::malloc(16);
  return p != nullptr;
}
