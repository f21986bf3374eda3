#!/usr/bin/env bash
# The density export end to end: cloudsky-sim --export-density writes a Mitsuba grid volume
# of a box across the default weather's clouds, cloudsky-vol-to-vdb turns it into OpenVDB,
# and reading the .vdb back gives every voxel and the box's placement again.
#   density_export.sh CLOUDSKY_SIM CLOUDSKY_VOL_TO_VDB
set -euo pipefail
sim=$1 vdb=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$sim" --export-density "$dir/d.vol" --box -2000,1500,-2000,2000,4000,2000 --voxel 40 --time 30 | tee "$dir/log"
grep -q "100x63x100 voxels" "$dir/log"
# The layer has cloud somewhere in a 4 km box of the default weather.
python3 - "$dir/d.vol" <<'PY'
import struct, sys
data = open(sys.argv[1], "rb").read()
assert data[:4] == b"VOL\x03", "magic"
nx, ny, nz = struct.unpack("<3i", data[8:20])
values = struct.unpack(f"<{nx * ny * nz}f", data[48:])
positive = sum(1 for v in values if v > 0)
assert positive > 0 and all(v >= 0 for v in values), (positive, min(values))
print(f"{positive} of {nx * ny * nz} voxels hold cloud")
PY
"$vdb" "$dir/d.vol" "$dir/d.vdb"
"$vdb" --check "$dir/d.vol" "$dir/d.vdb"
# Bad input: a file that is not a grid volume, and a box without a maximum.
echo nothing > "$dir/bad.vol"
if "$vdb" "$dir/bad.vol" "$dir/bad.vdb" 2> "$dir/err"; then exit 1; fi
grep -q "not a version-3 .vol file" "$dir/err"
if "$sim" --export-density "$dir/x.vol" --box 1,2,3,0,5,6 2> "$dir/err"; then exit 1; fi
grep -q "each maximum must be above its minimum" "$dir/err"
echo "density export: OK"
