#!/usr/bin/env bash
# numba keys a cached kernel by its own file alone: a kernel that calls another file's
# kept that one's old code after only the other file changed, and ran it (tests/
# test_workspace.py shows it). So when any source under SRC changed since STAMP was
# written, every cached kernel under SRC is dropped, to be compiled again on first use.
#   bash ros2_ws/clear_stale_kernels.sh SRC STAMP
set -euo pipefail
(($# == 2)) || { echo "usage: clear_stale_kernels.sh SRC STAMP" >&2; exit 2; }
src=$1 stamp=$2
[[ -d $src ]] || { echo "clear_stale_kernels.sh: no folder $src" >&2; exit 2; }
want=$(cd "$src" && find . -name '*.py' -not -path '*/__pycache__/*' -print0 | sort -z |
  xargs -0 -r sha256sum | sha256sum)
[[ $(cat "$stamp" 2>/dev/null) == "$want" ]] && exit 0
find "$src" -path '*/__pycache__/*' \( -name '*.nbi' -o -name '*.nbc' \) -delete
echo "$want" >"$stamp"
