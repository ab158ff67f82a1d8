# Fig. 3 in 4 shards on a GitHub Actions matrix, then one merge job that publishes reports/.
# Copy to .github/workflows/ to use it. Each shard's result is cached by the key and the
# shard, so a rerun with unchanged code and manifest integrates nothing; the merge gives
# the bytes of a single run (stickslip checks every shard before it writes anything).
name: fig3-matrix
on:
  workflow_dispatch:
  push:
    paths: ["experiments/**", "src/**", "Cargo.lock"]

env:
  MANIFEST: experiments/fig3.json
  SHARDS: 4

jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      matrix:
        k: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - run: cargo build --release --locked
      - id: key
        run: echo "key=$(target/release/stickslip key "$MANIFEST")" >> "$GITHUB_OUTPUT"
      - uses: actions/cache@v4
        with:
          path: results/${{ steps.key.outputs.key }}.shard-${{ matrix.k }}-of-${{ env.SHARDS }}.mcap
          key: stickslip-${{ steps.key.outputs.key }}-shard-${{ matrix.k }}-of-${{ env.SHARDS }}
      - run: target/release/stickslip run "$MANIFEST" --shard "${{ matrix.k }}/$SHARDS"
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.k }}-of-${{ env.SHARDS }}
          path: |
            results/${{ steps.key.outputs.key }}.shard-${{ matrix.k }}-of-${{ env.SHARDS }}.mcap
            results/${{ steps.key.outputs.key }}.shard-${{ matrix.k }}-of-${{ env.SHARDS }}.provenance.json

  merge:
    needs: shard
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - run: cargo build --release --locked
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*-of-${{ env.SHARDS }}
          path: results
          merge-multiple: true
      - name: Merge, recomputing a sample of every shard first
        run: target/release/stickslip merge --verify "$MANIFEST"
      - run: target/release/stickslip report "$MANIFEST"
      - uses: actions/upload-artifact@v4
        with:
          name: reports
          path: reports/
