#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# Repository hygiene (CTest repo_hygiene):
#  1. every tracked source, build and script file carries an SPDX licence
#     header in its first lines (LICENSE: BSD-3-Clause);
#  2. no file cites a document outside the repository: the model, the target
#     facts and the design are in docs/ (docs/model.md, docs/targets.md), so a
#     bare "MODEL.md"/"TARGETS.md"/"DESIGN.md" or a path into a shared folder
#     is a dangling reference.
# Usage: check_repo_hygiene.sh SOURCE_DIR
set -euo pipefail
cd "$1"
if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then echo "not a git checkout: skipped"; exit 0; fi
missing=()
while IFS= read -r f; do
  case "$f" in
    data/*|docs/results/*|tests/data/*|tests/fuzz/corpus*|tests/fuzz/repro*|tests/fuzz/pending*|tests/fuzz/missions/*|*/node_modules/*) continue ;;
  esac
  case "$f" in
    *.cpp|*.hpp|*.h|*.c|*.js|*.ld|*.py|*.sh|*.cmake|CMakeLists.txt|*/CMakeLists.txt) ;;
    *) head -c 2 "$f" 2>/dev/null | grep -q '#!' || continue ;;
  esac
  head -n 4 "$f" | grep -q 'SPDX-License-Identifier: BSD-3-Clause' || missing+=("$f")
done < <(git ls-files)
bad_refs=$(git grep -nE '(^|[^/a-z])(MODEL|TARGETS|DESIGN)\.md|shared/data/gis|\.\./shared/' -- . ':!tests/check_repo_hygiene.sh' || true)
fails=0
if ((${#missing[@]})); then echo "files without an SPDX header:"; printf '  %s\n' "${missing[@]}"; fails=$((fails + 1)); fi
if [[ -n "$bad_refs" ]]; then echo "references to documents outside the repository:"; echo "$bad_refs"; fails=$((fails + 1)); fi
echo "$((2 - fails)) passed, $fails failed"
exit $((fails > 0))
