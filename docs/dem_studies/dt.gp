set terminal pngcairo size 1000,650 font ',12'
set output '/work/main/docs/dem_studies/dt.png'
set datafile separator ','
set key bottom right
set xlabel 'dt / dt_c'
set ylabel 'peak sigma_1/sigma_3 (0.5 % window)'
set y2label 'CPU s (500 disks, re-settle + 5 % shear)'
set y2tics
set ytics nomirror
set xrange [0:0.3]
set title 'Time step: implicit dashpot 0.05-0.25 dt_c (limit 0.26), explicit dashpot at 0.06 dt_c (limit 0.068)'
plot '/work/main/docs/dem_studies/dt.csv' every ::1 using (strcol(2) eq 'implicit' ? $1 : 1/0):3 with linespoints pt 7 ps 1.5 title 'implicit, walls', \
     '' every ::1 using (strcol(2) eq 'implicit' ? $1 : 1/0):4 with linespoints pt 5 ps 1.3 title 'implicit, Love-Weber', \
     '' every ::1 using (strcol(2) eq 'explicit' ? $1 : 1/0):3 with points pt 9 ps 2 title 'explicit dashpot, walls', \
     '' every ::1 using 1:8 axes x1y2 with points pt 13 ps 1.3 title 'CPU s (right)'
