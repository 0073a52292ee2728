#!/usr/bin/env bash
# Points every citation of the project's former internal documents at the repository's own:
# "spec 3.1" -> "docs/theory.md 3.1" (docs/theory.md keeps those section numbers), "interfaces
# section N" -> docs/config.md (config keys: sections 2, 4, 9) or the README (the rest),
# algorithms.md -> docs/theory.md, interfaces.md -> docs/config.md. Idempotent; run from anywhere
# in the work tree after merging a branch that still cites them:
#   bash scripts/rewrite_doc_refs.sh
# tests/doc_refs (scripts/check_doc_refs.sh) fails while any tracked file still cites them.
set -euo pipefail
cd "$(git rev-parse --show-toplevel)"
changed=$(mktemp)
trap 'rm -f "$changed"' EXIT
git ls-files -z | grep -zv -e '^scripts/rewrite_doc_refs.sh$' -e '^scripts/check_doc_refs.sh$' \
  -e '^docs/figures/' -e '\.png$' |
  xargs -0 grep -lIZ -i -E 'spec( sections?)? [0-9]|the spec|interfaces sections? [0-9]|algorithms( sections?)? [0-9]|algorithms\.md|interfaces\.md|\.\./shared/' |
  tee "$changed" | xargs -0 -r perl -pi -e '
    s{\b[Ii]nterfaces sections? ([0-9]+)((?:,| and) [0-9]+)*(?: of the project spec)?}{($1 == 2 || $1 == 4 || $1 == 9) && !$2 ? "docs/config.md" : "the README"}ge;
    s{\balgorithms sections? (?=[0-9])}{docs/theory.md }g;
    s{\b[Ss]pec(?: sections?)? (?=[0-9])}{docs/theory.md }g;
    s{\b([Tt])he spec\x27s\b}{docs/theory.md\x27s}g;
    s{\b([Tt])he spec leaves\b}{$1he paper leaves}g;
    s{\b([Tt])he spec\b(?![-\w])}{docs/theory.md}g;
    s{(?:\.\./)*(?:shared/)?spec/algorithms\.md|\balgorithms\.md}{docs/theory.md}g;
    s{(?:\.\./)*(?:shared/)?spec/interfaces\.md|\binterfaces\.md}{docs/config.md}g;
  ' || true
# Longer citations can push C++ lines past the column limit: reformat the C++ files touched.
if command -v clang-format >/dev/null; then
  tr '\0' '\n' < "$changed" | grep -E '\.(cc|h|cpp|hpp)$' | grep -v '^fuzz/corpus/' |
    xargs -r clang-format -i || true
fi
echo "rewrote the citations in $(tr -cd '\0' < "$changed" | wc -c) files; check: bash scripts/check_doc_refs.sh"
