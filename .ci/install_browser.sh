#!/usr/bin/env bash
# Install Debian's Chromium for the headless browser tests of the meshcat replay.
# Idempotent: does nothing when /usr/bin/chromium is already there.
set -euo pipefail

if [ -x /usr/bin/chromium ]; then
    echo "install_browser: /usr/bin/chromium present ($(/usr/bin/chromium --version 2>/dev/null || echo '?'))"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
    SUDO="sudo"
fi

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
# chromium pulls in its own libraries (libnss3, libgbm1, ...); the fonts draw the text of
# meshcat's control panel and the replay legend. WebGL runs on SwiftShader, bundled with chromium.
$SUDO apt-get install -y -q --no-install-recommends \
    chromium \
    fonts-liberation \
    fonts-dejavu-core \
    ca-certificates
/usr/bin/chromium --version
