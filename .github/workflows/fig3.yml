# Example workflow: regenerate Fig. 3 with results/ cached by the config key, so a push
# that changes neither the manifest nor the numerics reuses the verified MCAP.
name: fig3
on: [push, pull_request]
jobs:
  fig3:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - name: Build
        run: cargo build --release --locked
      - name: Config key
        id: key
        run: echo "key=$(target/release/stickslip key experiments/fig3.json)" >> "$GITHUB_OUTPUT"
      - name: Restore results
        id: cache
        uses: actions/cache@v4
        with:
          path: results/${{ steps.key.outputs.key }}.mcap
          key: stickslip-results-${{ steps.key.outputs.key }}
      - name: Check a restored file by recomputing a sample of it (459 points)
        if: steps.cache.outputs.cache-hit == 'true'
        run: target/release/stickslip verify experiments/fig3.json
      - name: Run and report (no integration on a cache hit; the file is verified before use)
        run: make fig3
      - name: The committed report is what the code produces
        run: git diff --exit-code reports/
      - uses: actions/upload-artifact@v4
        with:
          name: reports
          path: reports/
