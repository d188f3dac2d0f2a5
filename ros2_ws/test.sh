#!/usr/bin/env bash
# The test command: set-up, ruff, every package's test/ and tests/.
# Extra arguments go to pytest.
set -euo pipefail
ws=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
"$ws/setup.sh" --extras  # the tests cover the extras too
# shellcheck disable=SC1091
source "$ws/env.sh"
cd "$ws/.."
echo "[test] ruff check"
ruff check .
echo "[test] pytest"
set +e
python -m pytest "$@"
rc=$?
set -e
if ((rc == 5)); then
  echo "[test] error: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
