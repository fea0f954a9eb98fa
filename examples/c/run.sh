#!/usr/bin/env bash
# Builds the C example against amble-capi's static library with the
# system C compiler and runs it (.ci/run calls this). The profile of the
# static library: $AMBLE_CAPI_PROFILE (default dev, as `cargo build`;
# CI passes test, whose artifacts `cargo test` has built).
set -euo pipefail
cd "$(dirname "$0")/../.."
profile="${AMBLE_CAPI_PROFILE:-dev}"
if [ "$profile" = test ]; then
  # CI, after `cargo test --workspace`: the same target selection's feature
  # resolution (dev-dependencies on), so that only amble-capi's static
  # library is new; `-p amble-capi` alone resolves the dependencies'
  # features differently and rebuilt most of them
  cargo build --locked --workspace --profile test --lib --tests
else
  cargo build --locked -p amble-capi --profile "$profile"
fi
# dev and test build into target/debug, every other profile into its name
dir="$profile"; case "$profile" in dev|test) dir=debug ;; esac
target="${CARGO_TARGET_DIR:-target}"
out="$target/c-example"
mkdir -p "$out"
cc -std=c99 -Wall -Wextra -Werror -pedantic -I crates/amble-capi/include \
   examples/c/walker.c "$target/$dir/libamble_capi.a" -lpthread -ldl -lm -o "$out/walker"
"$out/walker"
