#!/usr/bin/env bash
# Installs the build to a scratch prefix, renders from another working directory with the
# installed executable, builds an outside program against the installed CMake package, checks
# that both draw the same picture with a colour map that exists only in the install tree, and
# makes the .deb with CPack; the installed Python package draws the same picture.
# Usage: install_test.sh BUILD_DIR WORK_DIR SOURCE_DIR
set -euo pipefail
build=$1 work=$2 source=$3
rm -rf "$work"
mkdir -p "$work/elsewhere"
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
for f in bin/boldray include/boldray/boldray.h include/boldray/engine/study.h \
         share/boldray/colormaps/gray.json lib/cmake/boldray/boldrayConfig.cmake; do
  [[ -e "$prefix/$f" ]] || { echo "FAIL: $f is not installed"; exit 1; }
done
ls "$prefix"/lib*/libboldray.so* >/dev/null || { echo "FAIL: libboldray.so is not installed"; exit 1; }
# Found only through the install tree (neither the source tree nor BOLDRAY_DATA_DIR has it).
cp "$prefix/share/boldray/colormaps/viridis.json" "$prefix/share/boldray/colormaps/installed_only.json"
unset BOLDRAY_DATA_DIR
anat=/usr/lib/python3/dist-packages/nibabel/tests/data/anatomical.nii

cd "$work/elsewhere"
"$prefix/bin/boldray" render --anat "$anat" --cmap installed_only --size 96x80 --azimuth 30 \
  --elevation 10 -o cli.png 2>/dev/null

cmake -S "$source/tests/install/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer" "$anat" installed_only consumer.png
cmp cli.png consumer.png || { echo "FAIL: the consumer's picture differs from boldray render's"; exit 1; }
echo "ok   the installed boldray and an outside program draw the same picture"

# The installed Python package: imported from the prefix, it finds the installed data too.
python_dir=$(ls -d "$prefix"/lib/python3*/dist-packages)
PYTHONPATH="$python_dir" /usr/bin/python3 - "$anat" <<'PY'
import sys
import numpy as np
from PIL import Image
import boldray
picture = boldray.Study(sys.argv[1]).render(cmap="installed_only", size=(96, 80), azimuth=30,
                                            elevation=10)
cli = np.asarray(Image.open("cli.png").convert("RGB"))
assert np.array_equal(np.asarray(picture)[..., :3], cli), "the installed module's picture differs"
PY
echo "ok   the installed Python package draws the same picture (PYTHONPATH=${python_dir#$work/})"

(cd "$build" && cpack -G DEB -B "$work/deb" >/dev/null)
deb=$(ls "$work"/deb/boldray_*.deb)
contents=$(dpkg-deb -c "$deb")
for f in ./usr/bin/boldray ./usr/include/boldray/boldray.h ./usr/share/boldray/colormaps/hot.json \
         boldrayConfig.cmake libboldray.so; do
  grep -q -- "$f" <<<"$contents" || { echo "FAIL: $f is not in $(basename "$deb")"; exit 1; }
done
echo "ok   cpack made $(basename "$deb")"
