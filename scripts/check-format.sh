#!/usr/bin/env bash
# Fails when a C++ file of ours is not formatted by the repository's .clang-format.
# Run by ctest (test "clang_format"); fix with: clang-format -i FILE...
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find api cli engine storage tests bench -name '*.[ch]pp')
clang-format --dry-run -Werror "${files[@]}"
echo "check-format: ${#files[@]} files clean"
