#!/bin/bash
# Soak: plays a run in the viewer (a real window under Xvfb) at the fastest speed for a while
# and samples the viewer's resident memory every 10 s; passes when it stays flat (within ±5 % of
# the first sample taken after a minute of warm-up). Not part of CI's run: it takes 10 minutes.
#
# Usage: scripts/soak.sh [SECONDS (600)] [ANAT FUNC (default: synth dataset 1)] [VIEW OPTIONS...]
#   e.g. scripts/soak.sh 600 out/data/large-hcp/anat.nii.gz out/data/large-hcp/func.nii.gz \
#        --storage ondemand
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
shift || true
boldray=build/bin/boldray
work=$(mktemp -d)
trap 'rm -rf "$work"; [ -n "${viewer:-}" ] && kill "$viewer" 2>/dev/null || true' EXIT
if [ $# -ge 2 ]; then
  anat=$1 func=$2
  shift 2
else
  "$boldray" synth --dataset 1 --out "$work/data" > /dev/null
  anat=$work/data/anat.nii.gz func=$work/data/func.nii.gz
fi
cat > "$work/soak.script" <<SCRIPT
speed max
play
wait $((seconds + 30))
quit
SCRIPT
xvfb-run -a -s "-screen 0 1280x1024x24" "$boldray" view --anat "$anat" --func "$func" "$@" \
  --script "$work/soak.script" > "$work/viewer.log" 2>&1 &
wrapper=$!
# The viewer itself (xvfb-run's child), once it is up.
for _ in $(seq 100); do
  viewer=$(pgrep -o -f "^$boldray view" || true)  # the oldest: not a probe it forks
  [ -n "$viewer" ] && break
  sleep 0.2
done
[ -n "$viewer" ] || { cat "$work/viewer.log"; echo "soak: the viewer did not start"; exit 1; }
echo "soak: viewer pid $viewer, playing for $seconds s; RSS every 10 s (MB):"
samples=()
for ((elapsed = 10; elapsed <= seconds; elapsed += 10)); do
  sleep 10
  if ! kill -0 "$viewer" 2>/dev/null; then
    status=0
    wait "$wrapper" || status=$?
    cat "$work/viewer.log"
    echo "soak: the viewer stopped (status $status) after ${elapsed} s"
    exit 1
  fi
  rss=$(awk '/VmRSS/ {print int($2 / 1024)}' "/proc/$viewer/status")
  samples+=("$rss")
  echo "  ${elapsed} s: ${rss} MB"
done
kill "$viewer" 2>/dev/null || true
wait "$wrapper" 2>/dev/null || true
# Flat: every sample after the first minute within ±5 % of the one at 60 s.
/usr/bin/python3 - "${samples[@]}" <<'PY'
import sys
rss = [int(v) for v in sys.argv[1:]]
after = rss[5:] if len(rss) > 6 else rss
ref = after[0]
low, high = min(after), max(after)
flat = low >= 0.95 * ref and high <= 1.05 * ref
print(f"soak: {len(rss)} samples; after the first minute {low}..{high} MB around {ref} MB: "
      + ("flat (within 5 %)" if flat else "NOT flat"))
sys.exit(0 if flat else 1)
PY
