set terminal pngcairo size 1000,650 font ',12'
set output '/work/main/docs/dem_studies/rve.png'
set datafile separator ','
set logscale x
set xrange [300:10000]
set key top right
set xlabel 'disks'
set ylabel 'sigma_1/sigma_3 (0.5 % window)'
set y2label 'void ratio e0 at 5 kPa'
set y2tics
set ytics nomirror
set title 'RVE size at p = 50 kPa (walls, seeds 1-3 at 500 and 1500 disks; 20000: preparation failed): peak and residual stress ratio, e0'
plot '/work/main/docs/dem_studies/rve.csv' every ::1 using 1:5 with points pt 7 ps 1.5 title 'peak (walls)', \
     '' every ::1 using 1:6 with points pt 5 ps 1.3 title 'peak (Love-Weber)', \
     '' every ::1 using 1:8 with points pt 9 ps 1.3 title 'residual, last 2 % (walls)', \
     '' every ::1 using 1:3 axes x1y2 with linespoints pt 13 ps 1.3 title 'e0 (right axis)', \
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
