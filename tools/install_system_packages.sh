#!/usr/bin/env bash
# The system packages the tests need, from Debian: Chromium and ChromeDriver (the run report's headless-browser test,
# tests/test_run_report.py) and openssl (the README's deploy lines, tests/test_paper_notebooks.py). `make test` runs this
# first: nothing to do when all are there; else apt-get installs the missing ones (with sudo when not root); where that
# is not possible it stops, before any test runs, and prints the one command that would.
set -euo pipefail
missing=()
command -v chromium >/dev/null 2>&1 || missing+=(chromium)
command -v chromedriver >/dev/null 2>&1 || missing+=(chromium-driver)
command -v openssl >/dev/null 2>&1 || missing+=(openssl)
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
CMD="$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq ${missing[*]}"
if command -v apt-get >/dev/null 2>&1 && { [ -z "$SUDO" ] || sudo -n true 2>/dev/null; }; then
  echo "installing Debian's ${missing[*]} for the tests ..." >&2
  if bash -c "$CMD" >/dev/null; then exit 0; fi
fi
echo "make test: the tests need ${missing[*]}, which are not installed and could not be installed here." >&2
echo "  install them with:  $CMD" >&2
exit 1
