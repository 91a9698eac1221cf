# low_stress.png from low_stress.csv (docs/accuracy/low_stress.py writes both; docs/accuracy.md "Low mean stress")
# gnuplot -e "dir='docs/accuracy'" docs/accuracy/low_stress.gp   (dir: the folder of the CSV; default: this script's)
if (!exists('dir')) { _d(s) = strstrt(s, '/') ? s[1:strstrt(s, '/')] . _d(s[strstrt(s, '/') + 1:]) : ''; dir = exists('ARG0') ? _d(ARG0) : '.'; if (dir eq '') dir = '.' }
csv = dir . '/low_stress.csv'
set terminal pngcairo size 1500,640 enhanced font 'sans,11' linewidth 1.5
set output dir . '/low_stress.png'
set datafile separator ','
set datafile commentschars '#'
set multiplot layout 1,2 title 'Cost of a 300-increment path against the initial mean stress p0 (floor of p: p\_min = 1 Pa; open squares: killed at the timeout, crosses: stopped with exit 1)'
# ok: 1 completed, 0 killed at the timeout, -1 stopped with a nonzero exit
sel(m, i, ok) = (strcol('material') eq m && strcol('integrator') eq i && (ok == 1 ? strcol('status') eq 'completed' : ok == 0 ? strcol('status') eq 'timeout' : strcol('status')[1:5] eq 'exit_'))
do for [path in 'constant_p drained_triaxial'] {
  set title path noenhanced
  set xlabel 'p0 [Pa]'
  set ylabel 'CPU time of the path [s]'
  set logscale xy
  set grid
  set yrange [1e-3:1e5]
  set format y '10^{%L}'
  set format x '10^{%L}'
  set key top right box opaque font ',9' noenhanced
  plot for [k=1:4] csv using (strcol('path') eq path && sel(word('dem_micro dem_mcc paper_micro mcc_example', k), 'implicit', 1) ? column('p0') : 1/0):'cpu_s' \
         with linespoints lw 1.5 pt 7 lc k title word('default_calibration-microstructural default_calibration-modified_cam_clay paper_calibration-microstructural mcc_example', k) . ', implicit', \
       for [k=1:4] csv using (strcol('path') eq path && sel(word('dem_micro dem_mcc paper_micro mcc_example', k), 'explicit', 1) ? column('p0') : 1/0):'cpu_s' \
         with linespoints lw 1.5 dt 2 pt 5 lc k title word('default_calibration-microstructural default_calibration-modified_cam_clay paper_calibration-microstructural mcc_example', k) . ', explicit STOL 1e-4', \
       for [k=1:4] csv using (strcol('path') eq path && sel(word('dem_micro dem_mcc paper_micro mcc_example', k), 'explicit', 0) ? column('p0') : 1/0):'cpu_s' \
         with points pt 4 ps 2 lc k notitle, \
       for [k=1:4] csv using (strcol('path') eq path && sel(word('dem_micro dem_mcc paper_micro mcc_example', k), 'explicit', -1) ? column('p0') : 1/0):'cpu_s' \
         with points pt 2 ps 2.5 lw 2 lc k notitle
  unset logscale
}
unset multiplot
