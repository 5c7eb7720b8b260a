#!/usr/bin/env bash
# The installed rsoi runs every example manifest by name, from a directory that is not the source
# tree, with no environment variable: each manifests/*.json is installed under share/rsoi/manifests
# and the data files it names (phantoms, ...) resolve from there.
# Usage: run.sh <rsoi build dir> <source dir> <work dir>
set -euo pipefail
build=$(realpath "$1") src=$(realpath "$2") work=$(realpath -m "$3")
rm -rf "$work" && mkdir -p "$work/elsewhere"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
cd "$work/elsewhere"
for manifest in "$src"/manifests/*.json; do
  name=$(basename "$manifest" .json)
  installed=$prefix/share/rsoi/manifests/$name.json
  cmp "$manifest" "$installed" || { echo "run.sh: $name.json is not installed (RSOI_EXAMPLE_MANIFESTS)" >&2; exit 1; }
  env -u RSOI_PLUGIN_PATH -u RSOI_DATA_PATH "$prefix/bin/rsoi" validate "$name"
  if grep -q '"process"' "$manifest"; then
    echo "$name: split over processes (DDS); validated, not run"  # tests/integration/multiprocess runs it
    continue
  fi
  # ROS 2 endpoints with no peer here: on loopback, on a domain of their own (the arm's inputs
  # simply stay stale).
  dds_env=()
  if grep -q '"ros2"' "$manifest"; then
    dds_env=(CYCLONEDDS_URI="file://$src/tests/support/cyclonedds_loopback.xml" ROS_DOMAIN_ID=$((200 + $$ % 30)))
  fi
  # Configure and activate read every data file; half a second of sim time runs every plugin.
  env -u RSOI_PLUGIN_PATH -u RSOI_DATA_PATH "${dds_env[@]}" "$prefix/bin/rsoi" run "$name" -q --duration 0.5 --out "$work/out/$name"
  test -s "$work/out/$name/summary.json"
  echo "$name: ran"
done
echo "installed demos: ok"
