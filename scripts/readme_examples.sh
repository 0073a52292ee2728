#!/usr/bin/env bash
# Runs every command of the README's ```sh blocks (except the make lines, which are this test's
# callers) from the source root, with `build/app/biotrack` replaced by the binary under
# test. A command must exit 0, or the code its trailing `# exit N` comment states.
# usage: scripts/readme_examples.sh BIOTRACK_BINARY
set -uo pipefail
cd "$(dirname "$0")/.."
bin=$1
fail=0
count=0
/usr/bin/python3 - README.md > /tmp/biotrack-readme-commands.$$ <<'PY'
import re, sys
text = open(sys.argv[1]).read()
for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
    cmd = ""
    for line in block.splitlines():
        if line.rstrip().endswith("\\"):
            cmd += line.rstrip()[:-1] + " "
            continue
        cmd += line
        if cmd.strip() and not cmd.strip().startswith("make "):
            print(cmd.strip())
        cmd = ""
PY
while IFS= read -r line; do
  expect=0
  if [[ "$line" =~ \#\ exit\ ([0-9]+) ]]; then expect=${BASH_REMATCH[1]}; fi
  cmd=${line//build\/app\/biotrack/$bin}
  count=$((count + 1))
  out=$(bash -c "$cmd" 2>&1)
  rc=$?
  if [ "$rc" -ne "$expect" ]; then
    echo "README example failed (exit $rc, expected $expect): $line"
    echo "$out" | tail -5
    fail=1
  fi
done < /tmp/biotrack-readme-commands.$$
rm -f /tmp/biotrack-readme-commands.$$
echo "README examples: $count commands, $([ $fail -eq 0 ] && echo all passed || echo FAILURES)"
exit $fail
