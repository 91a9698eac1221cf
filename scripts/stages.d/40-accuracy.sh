# Stage 40: accuracy charts at small size (issue 7): work-precision diagrams,
# iso-error and failure maps, eq. (10) as written vs smooth form. The full-size
# charts of docs/accuracy/ come from `microplast-accuracy material-point`.
stage accuracy "$build/material/accuracy/microplast-accuracy" material-point --quick --model mcc --out "$results/accuracy"
