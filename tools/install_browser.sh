#!/usr/bin/env bash
# Debian's Chromium and ChromeDriver for the run report's headless-browser test (tests/test_run_report.py). `make test`
# runs this first: nothing to do when both are there; else apt-get installs them (with sudo when not root); where that is
# not possible it stops, before any test runs, and prints the one command that would.
set -euo pipefail
if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then exit 0; fi
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
CMD="$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium chromium-driver"
if command -v apt-get >/dev/null 2>&1 && { [ -z "$SUDO" ] || sudo -n true 2>/dev/null; }; then
  echo "installing Debian's chromium and chromium-driver for the headless-browser test ..." >&2
  if bash -c "$CMD" >/dev/null; then exit 0; fi
fi
echo "make test: the headless-browser test needs Chromium and ChromeDriver, which are not installed and could not be installed here." >&2
echo "  install them with:  $CMD" >&2
exit 1
