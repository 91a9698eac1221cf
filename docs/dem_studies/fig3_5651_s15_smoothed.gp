set terminal pngcairo size 1000,650 font ',12'
set output '/work/main/docs/dem_studies/fig3_5651_s15_smoothed.png'
set datafile separator ','
set multiplot layout 2,1
set key top left box opaque
set xlabel 'eps_1 [%]'
set ylabel 'sigma_1/sigma_3'
set yrange [0.5:4.5]
set title '5651 disks, p = 50 kPa: rows (1000-step means) and 0.5 % eps_1 window'
plot '/work/main/docs/dem_studies/fig3_5651_s15_smoothed.csv' every ::1 using 1:2 with lines lc rgb '#bbbbbb' title 'rows (walls; axis cut at 0.5 and 4.5)', \
     '' every ::1 using 1:3 with lines lw 2 title 'walls, 0.5 % window', '' every ::1 using 1:4 with lines lw 2 title 'Love-Weber, 0.5 % window', \
     2.2 with lines dt 2 lc rgb '#888888' title 'paper peak 2.2'
set ylabel 'strain [%] (compression positive)'
set yrange [*:*]
set key bottom left box opaque
set title 'volumetric strain'
plot '' every ::1 using 1:5 with lines lw 2 title 'eps_v'
unset multiplot
