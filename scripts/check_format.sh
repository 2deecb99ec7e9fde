#!/usr/bin/env bash
# Fails when a tracked C++ file is not laid out as .clang-format says (clang-format --dry-run).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${ROOT}"
mapfile -t FILES < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
clang-format --dry-run -Werror "${FILES[@]}"
echo "check_format.sh: ${#FILES[@]} files follow .clang-format"
