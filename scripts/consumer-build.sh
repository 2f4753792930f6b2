#!/usr/bin/env bash
# The installed package as a user sees it: installs the build in BUILD_DIR (default build) into a temporary prefix,
# builds examples/ there as an outside project with find_package(recal COMPONENTS ...), runs the examples on
# simulated recordings, builds register_clouds once more with pkg-config alone, and unpacks the .deb. register_clouds is configured
# with the registration component only, and that configure must not find OpenCV: registration needs Eigen and
# nanoflann. The installed pipeline headers must compile without OpenCV's include path.
# Usage: scripts/consumer-build.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=$(realpath "${1:-build}")
work=$(mktemp -d "${TMPDIR:-/tmp}/recal-consumer.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
jobs=${RECAL_JOBS:-$(nproc)}
fail() { echo "[recal] consumer build: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$prefix" >/dev/null
# The research harness (lab/: the study's experiments, its baseline, plotting) is not library API.
if find "$prefix" \( -path "*/recal/lab*" -o -name "study_keypoint_icp*" -o -name "*recal_lab*" -o -name "*recal-lab*" \) | grep -q .; then
  fail "the research harness (lab/) was installed"
fi
echo "[recal] consumer build: installed $(find "$prefix" -type f | wc -l) files, $(du -sh "$prefix" | cut -f1)"

# The consumer sees only the installed tree: no package registry, no source tree.
consumer=(-DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
cmake -S examples -B "$work/registration" "${consumer[@]}" -DRECAL_EXAMPLES=register_clouds >/dev/null
if grep -q '^OpenCV_DIR:' "$work/registration/CMakeCache.txt"; then
  fail "find_package(recal COMPONENTS registration) looked for OpenCV"
fi
cmake -S examples -B "$work/pipeline" "${consumer[@]}" -DRECAL_EXAMPLES="recalibrate;monitor" >/dev/null
cmake --build "$work/registration" -j "$jobs" >/dev/null
cmake --build "$work/pipeline" -j "$jobs" >/dev/null

"$work/registration/register_clouds"

# A 5 cm bump of the simulated cell: one reference and one current recording, and a stream of 4 frames before and
# 4 after it.
recal="$prefix/bin/recal"
"$recal" simulate --scenario camera-bump --variant x5 --out "$work/bump" >/dev/null
"$recal" simulate --scenario camera-bump --variant x5 --frames 4 --sequence --out "$work/stream" >/dev/null
"$work/pipeline/recalibrate" "$work/bump/reference" "$work/bump/current" | head -2
"$work/pipeline/monitor" "$work/bump/reference" "$work/stream" | tail -1

# The pipeline's installed headers without OpenCV: each compiles from the installed include tree, Eigen and
# nlohmann_json alone, and includes nothing of OpenCV's (-H lists every header read), wherever OpenCV is installed.
eigen_flags=$(pkg-config --cflags eigen3)
for header in "$prefix"/include/recal/pipeline/*.hpp; do
  name=$(basename "$header")
  # shellcheck disable=SC2086
  included=$(echo "#include \"recal/pipeline/$name\"" |
    "${CXX:-c++}" -std=c++17 -fsyntax-only -H -x c++ -I"$prefix/include" $eigen_flags - 2>&1) ||
    fail "recal/pipeline/$name does not compile without OpenCV's include path: $included"
  if grep -q "opencv2/" <<<"$included"; then fail "recal/pipeline/$name includes OpenCV"; fi
done
echo "[recal] consumer build: the pipeline headers compile without OpenCV"

# pkg-config: the same example from recal.pc's flags alone.
pkgconfig_libdir=$(find "$prefix" -name recal.pc -printf '%h\n')
export PKG_CONFIG_PATH="$pkgconfig_libdir${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
# shellcheck disable=SC2046
"${CXX:-c++}" -std=c++17 -O1 examples/register_clouds.cpp -o "$work/register_clouds_pc" \
  $(pkg-config --cflags --libs recal-registration)
"$work/register_clouds_pc" >/dev/null || fail "register_clouds built with pkg-config failed"
pkg-config --validate recal || fail "recal.pc does not validate"

# The .deb (cpack in the build folder): unpacked, it holds a working CLI and the CMake package.
(cd "$build_dir" && cpack -G DEB >/dev/null)
deb=$(ls "$build_dir"/recal_*.deb)
dpkg-deb -x "$deb" "$work/deb"
[[ -f "$work/deb/usr/lib/cmake/recal/recal-config.cmake" ]] || fail "$deb has no recal-config.cmake"
"$work/deb/usr/bin/recal" --version >/dev/null || fail "the CLI in $deb does not run"
echo "[recal] consumer build: examples built against the installed package and run; $(basename "$deb") checked"
