// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
/* sarrt/version.h: the release of the runtime's API, usable from C and C++.
 *
 * Semantic versioning (CHANGELOG.md): MAJOR changes when a call, a type or
 * the pack format stops working as before, MINOR when something is added,
 * PATCH for fixes. The top-level CMake project() version is the same number;
 * the CTest sarrt_version_matches_project fails if the two differ. Compare
 * releases in the preprocessor with SARRT_VERSION_NUMBER, e.g.
 *   #if SARRT_VERSION_NUMBER < SARRT_MAKE_VERSION(0, 2, 0)
 */
#ifndef SARRT_VERSION_H
#define SARRT_VERSION_H

#define SARRT_VERSION_MAJOR 0
#define SARRT_VERSION_MINOR 2
#define SARRT_VERSION_PATCH 0

/* One integer per release: MAJOR * 10000 + MINOR * 100 + PATCH (each part < 100). */
#define SARRT_MAKE_VERSION(major, minor, patch) ((major) * 10000L + (minor) * 100L + (patch))
#define SARRT_VERSION_NUMBER SARRT_MAKE_VERSION(SARRT_VERSION_MAJOR, SARRT_VERSION_MINOR, SARRT_VERSION_PATCH)

#define SARRT_VERSION_STR_(x) #x
#define SARRT_VERSION_STR(x) SARRT_VERSION_STR_(x)
/* "MAJOR.MINOR.PATCH" */
#define SARRT_VERSION_STRING                                                    \
  SARRT_VERSION_STR(SARRT_VERSION_MAJOR) "." SARRT_VERSION_STR(SARRT_VERSION_MINOR) "." \
  SARRT_VERSION_STR(SARRT_VERSION_PATCH)

#endif /* SARRT_VERSION_H */
