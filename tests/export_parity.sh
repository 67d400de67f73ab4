#!/usr/bin/env bash
# ONNX export tooling: each architecture exported with small random weights
# loads in OpenCV 4.6 and matches PyTorch (tools/export/parity_test.py).
set -uo pipefail
src=$1
if ! /usr/bin/python3 -c "import torch, torchvision, onnx, cv2" 2>/dev/null; then
  echo "skip: /usr/bin/python3 lacks torch/torchvision/onnx/cv2 (apt-get install python3-torch python3-torchvision python3-onnx python3-opencv)"
  exit 77
fi
/usr/bin/python3 "$src/tools/export/parity_test.py" 2>&1 | grep -vE "Warning|_C\._jit|^\s*$|warnings.warn"
exit "${PIPESTATUS[0]}"
