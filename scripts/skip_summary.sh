#!/usr/bin/env bash
# Prints how many tests of the last ctest run in BUILD_DIR were skipped, and why (the message of
# each GTEST_SKIP), so that a green run cannot hide them.
#   bash scripts/skip_summary.sh BUILD_DIR
set -euo pipefail
LOG="${1:?usage: $0 BUILD_DIR}/Testing/Temporary/LastTest.log"
[[ -f "${LOG}" ]] || exit 0
awk '
  /^[0-9]+\/[0-9]+ Testing: / { name = $3 }
  / Skipped$/ && name != "" { getline reason; why[reason]++; names[reason] = names[reason] " " name; total++ }
  END {
    printf "skipped tests: %d\n", total
    for (r in why) printf "  %d skipped: %s\n", why[r], r
  }' "${LOG}"
