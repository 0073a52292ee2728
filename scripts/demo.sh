#!/usr/bin/env bash
# The README's first command (`make demo`, after set-up and build): the main job on the default
# problem. Results go to runs/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin="$build/src/app/biotrack"
out=runs/demo
mkdir -p "$out"
has() { "$bin" --help 2>/dev/null | grep -qE "^  $1( |$)"; }
if has tune; then
  "$bin" tune configs/tune/paper.yaml --out "$out/tune"
  if has verify; then
    "$bin" verify "$out/tune/tuned.yaml" --disturbance-bound 0.5,0.5 --out "$out/verify" || true
  fi
else
  # Until the tuner is built: the paper's scenarios, conventional against bioinspired.
  printf '%-24s %8s %10s %10s %10s %10s\n' scenario status "ISE e1" "max|vr|" "max|dvr|" "max|tau|"
  for c in circle_cb_smc circle_bb_bsmc step_path_cb_smc step_path_bb_bsmc; do
    "$bin" simulate "configs/paper/$c.yaml" --out "$out/$c" -q || true
    /usr/bin/python3 - "$out/$c/summary.json" "$c" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); m = s["metrics"]
print("%-24s %8s %10.4g %10.4g %10.4g %10.4g" % (sys.argv[2], s["status"], m["ise"]["e1"],
      m["max_abs"]["vr"], m["max_step"]["vr"], max(m["max_abs"]["tau_l"], m["max_abs"]["tau_r"])))
PY
  done
fi
echo "results in $out/"
