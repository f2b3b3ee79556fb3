#!/usr/bin/env bash
# Installs build/release into a temporary prefix and builds the two out-of-tree consumers
# against it: examples/consumer (isac::isac_solvers, solves Rosenbrock with Ipopt) and
# examples/consumer_expr (isac::isac_expr only), the latter with toml++, nlohmann-json and
# Ipopt made unfindable, which proves find_package(isac COMPONENTS expr) does not ask for them.
# Usage: scripts/check_package.sh [build-dir]   (default build/release; built already)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/release}"
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT

cmake --install "$build" --prefix "$prefix/install" >/dev/null

# Nothing of the project is installed under another package's name (issue 20): no libhsl*
# (the KKT factorisation is libisac_ldl_kkt.so, which Ipopt gets through HSLLoader.h's
# LSL_setMA27, so a real HSL elsewhere on the machine keeps its name and its meaning).
if found=$(find "$prefix/install" -name 'libhsl*' -print -quit) && [[ -n "$found" ]]; then
  echo "check_package: $found is installed under HSL's name" >&2
  exit 1
fi
if [[ -z "$(find "$prefix/install" -name 'libisac_ldl_kkt.so*' -print -quit)" ]]; then
  echo "check_package: libisac_ldl_kkt.so (the KKT factorisation) is not installed" >&2
  exit 1
fi

cmake -S "$root/examples/consumer" -B "$prefix/consumer-build" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix/install" >/dev/null
cmake --build "$prefix/consumer-build" -j2 >/dev/null
"$prefix/consumer-build/consumer"

# pkg-config sees no modules at all (no Ipopt); CMake may not find toml++ or nlohmann-json.
PKG_CONFIG_LIBDIR=/nonexistent PKG_CONFIG_PATH= \
  cmake -S "$root/examples/consumer_expr" -B "$prefix/consumer-expr-build" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix/install" \
  -DCMAKE_DISABLE_FIND_PACKAGE_tomlplusplus=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_PkgConfig=ON >/dev/null
cmake --build "$prefix/consumer-expr-build" -j2 >/dev/null
"$prefix/consumer-expr-build/consumer_expr"

# The include layout of the layers (README "Layout"): headers by their path from the project root,
# the sub-folders of problems/ and estimation/ included, none left at a path from before the
# layers were folders.
for header in support/subprocess.hpp expr/expr.hpp problems/nlp/nlp.hpp \
    problems/model/start_paths.hpp problems/scenario/scenario_io.hpp problems/testset/problem_set.hpp \
    solvers/solver_catalog.hpp design/stage_design.hpp estimation/mission.hpp \
    estimation/studies/sweep_file.hpp; do
  if [[ ! -f "$prefix/install/include/isac/$header" ]]; then
    echo "check_package: isac/$header is not installed" >&2
    exit 1
  fi
done
for old in problems/nlp.hpp problems/stage.hpp estimation/subprocess.hpp solvers/stage_design.hpp \
    estimation/sweep_file.hpp; do
  if [[ -e "$prefix/install/include/isac/$old" ]]; then
    echo "check_package: isac/$old is installed at its old path" >&2
    exit 1
  fi
done

# The include layout: nothing installed is reachable as a bare <expr/...>.
if grep -rqE '#include [<"](support|expr|problems|solvers|design|estimation)/' "$prefix/install/include"; then
  echo "check_package: an installed header includes a bare <layer/...> path" >&2
  exit 1
fi
echo "check_package: ok"
