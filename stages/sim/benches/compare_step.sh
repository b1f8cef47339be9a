#!/usr/bin/env bash
# The step bench at two commits, side by side in one run: builds
# `cargo bench -p stance-sim --bench step` at BASE (a git worktree in a
# temporary folder, its own target folder) and in this checkout, then runs
# the two alternately ROUNDS times and prints, per step size, the median of
# each build's per-round medians and their ratio (this checkout / BASE).
#
#     stages/sim/benches/compare_step.sh BASE [ROUNDS]
#
# BASE must have the bench (or be given as a built binary with
# BASE_BIN=/path/to/step). The checksums must agree: both builds simulate
# the same thing.
set -euo pipefail
base="${1:?usage: compare_step.sh BASE_COMMIT [ROUNDS]}"
rounds="${2:-7}"
root="$(git rev-parse --show-toplevel)"
work="$(mktemp -d)"
trap 'git -C "$root" worktree remove --force "$work/src" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
bench_bin() { # dir target -> path of the built step bench
  (cd "$1" && CARGO_TARGET_DIR="$2" cargo bench -p stance-sim --bench step --no-run 2>&1 | sed -n 's/.*Executable.*(\(.*\)).*/\1/p' | tail -n 1)
}
if [ -z "${BASE_BIN:-}" ]; then
  git -C "$root" worktree add -q --detach "$work/src" "$base"
  BASE_BIN="$(bench_bin "$work/src" "$work/target")"
fi
HEAD_BIN="$(bench_bin "$root" "${CARGO_TARGET_DIR:-$root/target}")"
for _ in $(seq "$rounds"); do
  "$BASE_BIN" --repeats 9 | sed 's/^/base /'
  "$HEAD_BIN" --repeats 9 | sed 's/^/head /'
done | awk '
  $2 == "checksum" { sum[$1] = $3; next }
  { key = $7; t[$1, key] = t[$1, key] " " $9; keys[key] = 1 }
  function median(s,   a, n, i, j, x) {
    n = split(s, a, " ")
    for (i = 2; i <= n; i++) { x = a[i]; for (j = i - 1; j >= 1 && a[j] + 0 > x + 0; j--) a[j + 1] = a[j]; a[j + 1] = x }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  END {
    for (k in keys) { b = median(t["base", k]); h = median(t["head", k]); printf "h = %s ms: base %.2f ms, head %.2f ms per 200 ms simulated, head/base %.3f\n", k, b, h, h / b }
    printf "checksums: base %s, head %s (%s)\n", sum["base"], sum["head"], sum["base"] == sum["head"] ? "the same simulation" : "DIFFERENT simulations"
  }' | sort
