set terminal pngcairo size 1400,600 font ',11'
set output '/work/main/docs/dem_studies/prep_servo.png'
set datafile separator ','
set multiplot layout 1,2 title 'Preparation to 5 kPa (compaction at a size-independent strain rate): overshoot at jamming grows with the box'
set xlabel 'step'
set ylabel 'p [kPa]'
set logscale y
set yrange [0.1:3000]
set grid
set key top left
plot for [n in '500 1500 5651 20000'] '/work/main/docs/dem_studies/prep_servo.csv' u ($1==n+0 ? $2 : 1/0):($3>0?$3:0.1) w l lw 1.5 t n.' disks', 5 dt 2 lc rgb 'black' t 'target 5 kPa'
unset logscale y
set yrange [0.2:0.3]
set ylabel 'void ratio e'
set key top right
plot for [n in '500 1500 5651 20000'] '/work/main/docs/dem_studies/prep_servo.csv' u ($1==n+0 ? $2 : 1/0):4 w l lw 1.5 t n.' disks', 0.2685 dt 2 lc rgb 'red' t 'paper e0'
unset multiplot
