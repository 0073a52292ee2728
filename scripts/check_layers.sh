#!/usr/bin/env bash
# The tree's layers point down: every `#include "biotrack/<area>/..."` in an area's files names
# the area itself or one the table below lets it use, and the robot's runtime library
# (libbiotrack_runtime.so, when given) holds none of the simulator, the tuner or the analysis;
# neither it nor the command (when given) holds a path of the source tree (built with
# -ffile-prefix-map, so an internal error names src/..., not the folder the tree was cloned in);
# and no public header includes an internal one (<area>/internal/, not installed).
# usage: scripts/check_layers.sh SOURCE_ROOT [RUNTIME_LIBRARY [COMMAND]]
set -uo pipefail
root=$1
lib=${2:-}
cli=${3:-}

# What each area may include, besides itself (the README's "Layers", bottom to top).
declare -A allowed=(
  [core]=""
  [io]="core"
  [model]="core"
  [reference]="core"
  [control]="core model reference"
  [estimation]="core model"
  [runtime]="core model reference control estimation"
  [config]="core io model reference control estimation runtime"
  [deploy]="core io model reference control estimation runtime config"
  [sim]="core io model reference control estimation runtime config"
  [campaign]="core io model reference control estimation runtime config sim"
  [analysis]="core io model reference control estimation runtime config sim"
  [tuning]="core io model reference control estimation runtime config sim campaign analysis"
  [workflows]="core io model reference control estimation runtime config sim campaign analysis tuning"
  [runtime_c]="core io model reference control estimation runtime config deploy"
)
# Where each area's files are.
declare -A dirs=([analysis]=analysis/biotrack/analysis [tuning]=tuning/biotrack/tuning
                 [runtime_c]=src/runtime_c)

fail=0
for area in "${!allowed[@]}"; do
  dir=$root/${dirs[$area]:-src/biotrack/$area}
  if [ ! -d "$dir" ]; then
    echo "FAIL: area $area: no folder $dir"
    fail=1
    continue
  fi
  while IFS= read -r hit; do
    file=${hit%%:*}
    used=$(sed -E 's|.*#include "biotrack/([a-z_]+)/.*|\1|' <<<"$hit")
    [ "$used" = "$area" ] && continue
    case " ${allowed[$area]} " in
      *" $used "*) ;;
      *) echo "FAIL: ${file#"$root"/} ($area) includes biotrack/$used/, a layer it may not use"
         fail=1 ;;
    esac
  done < <(grep -HE '^#include "biotrack/[a-z_]+/' "$dir"/*.h "$dir"/*.cc "$dir"/internal/*.h \
             2>/dev/null)
done
# A public header (not under an area's internal/) includes no internal one: the internal headers
# are not installed, so an installed header that needed one would not compile.
while IFS= read -r hit; do
  echo "FAIL: ${hit%%:*} is a public header and includes an internal one: ${hit#*:}"
  fail=1
done < <(for base in src/biotrack tuning/biotrack analysis/biotrack; do
           find "$root/$base" -name '*.h' -not -path '*/internal/*' \
             -exec grep -HE '^#include "biotrack/[a-z_]+/internal/' {} +
         done | sed "s|^$root/||")
# Every area under src/biotrack is in the table (a new one must say where it sits).
for dir in "$root"/src/biotrack/*/; do
  area=$(basename "$dir")
  if [ -z "${allowed[$area]+set}" ]; then
    echo "FAIL: src/biotrack/$area is in no layer of scripts/check_layers.sh"
    fail=1
  fi
done

if [ -n "$lib" ]; then
  # The runtime library's own code: no simulator, integrator, tuner, campaign or analysis.
  leaked=$(nm -C --defined-only "$lib" | grep -E 'biotrack::(Simulate|OdeSolver|Evaluator|Tune|RunCampaign|Verify)' | head -5)
  if [ -n "$leaked" ]; then
    echo "FAIL: $lib holds code above its layer:"
    echo "$leaked"
    fail=1
  fi
  needed=$(objdump -p "$lib" | awk '/NEEDED/ {print $2}' | tr '\n' ' ')
  for dep in sundials nlopt ceres muparser; do
    case "$needed" in
      *"$dep"*) echo "FAIL: $lib needs $dep ($needed)"; fail=1 ;;
    esac
  done
fi
# A sanitizer build records its sources' paths for its reports (clang does not remap those):
# the test of such a build sets BIOTRACK_LAYERS_SKIP_PATHS and the path check is left out.
paths_checked=""
if [ -z "${BIOTRACK_LAYERS_SKIP_PATHS:-}" ]; then
  for built in ${lib:+"$lib"} ${cli:+"$cli"}; do
    if [ ! -f "$built" ] || ! command -v strings > /dev/null; then
      echo "FAIL: cannot look for source paths in $built (no such file, or no strings(1))"
      fail=1
      continue
    fi
    # Its library search path (a shared-library build's RUNPATH into the build tree) is no
    # source path of the code.
    runpath=$(objdump -p "$built" | awk '/RUNPATH|RPATH/ {print $2}')
    paths=$(strings -a "$built" | grep -F -e "$root/" -e "$(cd "$root" && pwd -P)/" |
            { if [ -n "$runpath" ]; then grep -vxF "$runpath"; else cat; fi; } | head -3)
    if [ -n "$paths" ]; then
      echo "FAIL: $built holds paths of the source tree:"
      echo "$paths"
      fail=1
    fi
  done
  paths_checked="; no source path in what was given"
else
  echo "note: source paths not checked (BIOTRACK_LAYERS_SKIP_PATHS: a sanitizer build)"
fi
[ $fail -eq 0 ] && echo "layers: every include points down${lib:+; the runtime library holds only the controller and the deployment reader}; no public header includes an internal one${paths_checked}"
exit $fail
