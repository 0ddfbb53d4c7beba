#!/usr/bin/env bash
# The HTML reports in a real browser: a run, a sweep (with its members) and a trade-off, each
# written with record.report = true, loaded by headless Chromium from their files
# (check_report.py: no console error, every figure decoded). Installs Debian's chromium when it
# is missing (as root, through apt-get). Usage: tests/browser/run.sh [OUT], OUT defaulting to
# target/ci-report; the run's page is photographed to OUT/report.png.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-target/ci-report}
if ! command -v chromium >/dev/null; then
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium >/dev/null
fi
rm -rf "$out"
dem2d() { cargo run --release --quiet -- "$@"; }
dem2d run small --quiet --set record.report=true --set record.force_chains=true --out "$out/run"
dem2d sweep small --key contact.p_pl --values inf,1e9 --seeds 2 --quiet \
    --set run.t_end=1e-3 --set record.report=true --out "$out/sweep"
dem2d tradeoff small --dt-factors 1,4 --quiet --set run.t_end=1e-3 --set record.report=true \
    --out "$out/tradeoff" >/dev/null
python3 tests/browser/check_report.py --screenshot "$out/report.png" \
    "$out/run/report.html" "$out/sweep/report.html" "$out/sweep/p_pl=1e9-seed1/report.html" \
    "$out/tradeoff/report.html" "$out/tradeoff/rapier/report.html"
