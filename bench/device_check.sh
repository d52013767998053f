#!/bin/bash
# The one device check, for a session lent a GPU machine (issue 14: Table 6 on a GPU; issue 13:
# what the paper tier costs there): the wall-clock benchmark at the paper tier's shapes on the
# GPU, HD vs Diffuser on the three mazes and Hopper, written where the device tool returns
# files. Under 10 minutes on an H100. From this checkout's root:
#   bash bench/device_wheels.sh                      # here, once: the wheels the GPU image lacks
#   device run, carry [".whl"], timeout_s 600:  bash bench/device_check.sh
# then copy the results file it returns (paper-parallel-cuda.json) into results/table6_wallclock/
# and render `hdbench report table6_wallclock`. HDB_DEVICE / HDB_ARGS / PYTHON override the defaults
# (e.g. HDB_DEVICE=cpu HDB_ARGS="--tier smoke --envs umaze" to try the script on a CPU).
set -uo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-/tmp/device-check}
PYTHON=${PYTHON:-python3}
mkdir -p "$OUT"
export PYTHONUNBUFFERED=1
if [ -d .whl ]; then
  "$PYTHON" -m pip install -q --no-index --no-deps --no-compile --no-cache-dir --upgrade \
    --target /tmp/site .whl/*.whl || exit 1
  export PYTHONPATH=/tmp/site
fi
export PYTHONPATH=$PWD${PYTHONPATH:+:$PYTHONPATH}
device=${HDB_DEVICE:-cuda}
touch "$OUT/.start"
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,memory.total,driver_version \
  --format=csv | tee "$OUT/gpu.csv"
# shellcheck disable=SC2086 # HDB_ARGS is a list of flags
timeout 540 "$PYTHON" bench/wallclock.py ${HDB_ARGS:---tier paper --repeats 3} \
  --parallel-levels --device "$device" 2>&1 | tee "$OUT/wallclock.log"
# The results file, under its usual name (results/table6_wallclock/<tier>-parallel-<device>.json).
find results/table6_wallclock -name '*.json' -newer "$OUT/.start" -exec cp {} "$OUT/" \;
rm -f "$OUT/.start"
