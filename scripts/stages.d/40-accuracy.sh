# shellcheck shell=bash
# Stage 40: accuracy charts at small size (issue 7): work-precision diagrams
# of modified Cam-clay on the constant-p and cyclic paths, its iso-error and
# failure maps at the four start points (6 x 11 increments), eq. (10) as
# written vs the smooth form; paper calibration (material/data/paper_calibration.json).
# The full-size charts of docs/accuracy/ (both models, all paths, FE scenes)
# are the commands of docs/accuracy.md.
stage accuracy "$build/material/accuracy/microplast-accuracy" material-point --quick --model mcc \
  --paths constant_p cyclic --out "$results/accuracy"
