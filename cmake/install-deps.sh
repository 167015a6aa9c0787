#!/usr/bin/env bash
# Installs the Debian 12 packages gaitlab builds and tests with, only those missing (idempotent, as root).
# python3-torch (examples/torch_dqn.py) is optional and not installed here.
set -euo pipefail
packages=(g++ cmake ninja-build libbox2d-dev libeigen3-dev libopencv-core-dev libopencv-imgproc-dev
  libopencv-imgcodecs-dev libopencv-videoio-dev libyaml-cpp-dev libcli11-dev libspdlog-dev
  nlohmann-json3-dev pkg-config libcpp-httplib-dev libgtest-dev libbenchmark-dev
  pybind11-dev python3-dev python3-numpy
  libcairo2-dev fonts-dejavu-core  # figures: PNG and PDF through cairo, text in DejaVu Sans
  poppler-utils librsvg2-bin libxml2-utils  # render's tests: pdftoppm, pdftotext, rsvg-convert, xmllint
  chromium  # chromium: the live page's browser test (skipped without it)
  python3-optuna python3-psycopg2 python3-sklearn python3-yaml  # gaitlab tune: Optuna 3.1, its PostgreSQL
  # driver, fANOVA, and YAML for comparing a study's experiment on resume
  postgresql)  # gaitlab tune's tests: a private server on 127.0.0.1 (tests/tune_postgres.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
