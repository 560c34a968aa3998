#!/usr/bin/env bash
# Follows the README as a new user would: every `dfcont ...` line of its sh blocks, in order,
# then its Python blocks, in a fresh export of the repository (so out/ starts empty), with the
# given build's dfcont first on PATH. Fails on the first command that exits non-zero (a
# clobbering command is refused with exit 2, so it fails too). Usage: scripts/readme_walk.sh [build]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
git -C "$root" archive HEAD | tar -x -C "$work"
cp "$root/README.md" "$work/README.md"  # the README as it is now, committed or not
export PATH="$build:$PATH" PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}" DFCONT_PNG="${DFCONT_PNG:-1}"
cd "$work"
# sh blocks: dfcont lines with their continuations, comments dropped.
/usr/bin/python3 - README.md > commands.txt <<'PY'
import re, sys
lines, block, out = open(sys.argv[1]).read().splitlines(), None, []
i = 0
while i < len(lines):
    l = lines[i]
    if l.startswith("```"):
        block = None if block is not None else l[3:].strip()
    elif block == "sh" and l.startswith("dfcont "):
        cmd = l
        while cmd.rstrip().endswith("\\") and i + 1 < len(lines):
            i += 1
            cmd = cmd.rstrip()[:-1] + " " + lines[i].strip()
        out.append(re.sub(r"\s+#.*$", "", cmd).strip())
    i += 1
print("\n".join(out))
PY
n=0
while IFS= read -r cmd; do
  n=$((n + 1))
  start=$SECONDS
  if ! bash -c "$cmd" > "step$n.out" 2> "step$n.err"; then
    echo "readme walk: step $n failed: $cmd" >&2
    cat "step$n.err" >&2
    exit 1
  fi
  printf 'readme walk: %2d ok (%4d s): %s\n' "$n" "$((SECONDS - start))" "$cmd" >&2
done < commands.txt
# Python blocks, each run as a script from the repository root.
/usr/bin/python3 - README.md <<'PY'
import subprocess, sys
text, blocks, cur = open(sys.argv[1]).read().splitlines(), [], None
for l in text:
    if l.startswith("```python"):
        cur = []
    elif l.startswith("```") and cur is not None:
        blocks.append("\n".join(cur)); cur = None
    elif cur is not None:
        cur.append(l)
for k, b in enumerate(blocks):
    r = subprocess.run(["/usr/bin/python3", "-c", b], capture_output=True, text=True)
    if r.returncode:
        sys.exit(f"readme walk: Python block {k + 1} failed:\n{b}\n{r.stderr}")
    print(f"readme walk: Python block {k + 1} ok: {r.stdout.strip()}", file=sys.stderr)
PY
echo "readme walk: all $n commands and the Python blocks ran" >&2
