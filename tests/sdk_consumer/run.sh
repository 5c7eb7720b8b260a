#!/usr/bin/env bash
# Installs RSOI into a temporary prefix, then builds and checks, against that prefix only:
# this consumer project and sdk/template. Usage: run.sh <rsoi build dir> <source dir> <work dir>
set -euo pipefail
build=$(realpath "$1") src=$(realpath "$2") work=$(realpath -m "$3")
rm -rf "$work" && mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
export CCACHE_BASEDIR=$work CCACHE_NOHASHDIR=1
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

echo "== sdk_consumer"
cmake -S "$src/tests/sdk_consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >/dev/null
cmake --build "$work/consumer"
"$work/consumer/consumer_conformance"
"$work/consumer/consumer_deployment"
"$prefix/bin/rsoi" conformance "$work/consumer/rsoi_plugins/vector_limiter/plugin.json"

echo "== template"
cp -r "$src/sdk/template" "$work/template-src"
cmake -S "$work/template-src" -B "$work/template" -G Ninja -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >/dev/null
cmake --build "$work/template"
ctest --test-dir "$work/template" --output-on-failure
"$prefix/bin/rsoi" conformance "$work/template/rsoi_plugins/force_scaler/plugin.json"

echo "== the installed rsoi runs the in-tree demo and finds its plugins with no environment variable"
(cd "$work" && env -u RSOI_PLUGIN_PATH "$prefix/bin/rsoi" run "$src/manifests/hello.json" -q --out "$work/hello")
test -s "$work/hello/signal.csv"
echo "sdk_consumer: ok"
