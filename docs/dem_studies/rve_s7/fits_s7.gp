set terminal pngcairo size 1300,560 font ',11'
set output 'fits_s7.png.tmp'
set termoption noenhanced
set datafile separator ','
set multiplot layout 1,2 title 'kappa and n against the specimen size at the fixed servo (fit of regenerate_default.sh --dry-run, 95 % intervals)'
set logscale x
set xrange [350:30000]
set grid
set key top right font ',9'
set xlabel 'disks'
set ylabel 'kappa = a/b'
plot 'fits_s7.csv' every ::1 using ($2*(0.96+0.02*$3)):4:5:6 with yerrorbars pt 7 title 'per seed (x shifted by seed)', 0.813 dt 3 lc rgb 'red' title 'paper 0.813'
set ylabel 'n of eq. (7)'
plot 'fits_s7.csv' every ::1 using ($2*(0.96+0.02*$3)):7:8:9 with yerrorbars pt 7 title 'per seed (x shifted by seed)', 0.6 dt 3 lc rgb 'red' title 'paper 0.6'
unset multiplot
