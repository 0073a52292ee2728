#!/usr/bin/env bash
# Fails if a tracked text file cites a document the repository does not have: the project's
# former internal spec ("spec 4.5", "interfaces section 2", algorithms.md, interfaces.md,
# style.md and its "habits", ../shared/), or a section of docs/theory.md that does not exist ("docs/theory.md 4.9").
# Fix with: bash scripts/rewrite_doc_refs.sh (then check the sections it names).
set -uo pipefail
cd "${1:-$(dirname "$0")/..}"
fail=0
files=$(git ls-files | grep -v -e '^scripts/rewrite_doc_refs.sh$' -e '^scripts/check_doc_refs.sh$' \
  -e '^docs/figures/' -e '\.png$')
hits=$(printf '%s\n' $files | xargs -r grep -nIH -i -E \
  '\bspec( sections?)? [0-9]|interfaces sections? [0-9]|algorithms( sections?)? [0-9]|algorithms\.md|interfaces\.md|style\.md|style habit|\.\./shared/' 2>/dev/null)
if [ -n "$hits" ]; then
  echo "cites a document the repository does not have (run scripts/rewrite_doc_refs.sh):"
  echo "$hits"
  fail=1
fi
# Every "docs/theory.md N[.M]" names a section heading of docs/theory.md.
if [ -f docs/theory.md ]; then
  sections=$(grep -oE '^#{2,3} [0-9]+(\.[0-9]+)?' docs/theory.md | awk '{print $2}' | tr '\n' ' ')
  bad=$(printf '%s\n' $files | xargs -r grep -nIH -oE 'docs/theory\.md [0-9]+(\.[0-9]+)?' 2>/dev/null |
    awk -v have=" $sections" '{ n = $NF; if (index(have, " " n " ") == 0) print "docs/theory.md has no section " n ": " $0 }')
  if [ -n "$bad" ]; then
    echo "$bad"
    fail=1
  fi
else
  echo "docs/theory.md is missing"
  fail=1
fi
[ $fail -eq 0 ] && echo "doc references: all point at documents the repository has"
exit $fail
