set terminal pngcairo size 1400,600 font ',11'
set output 'docs/dem_studies/fits/fits.png'
set termoption noenhanced
set multiplot layout 1,2 title 'eq. (7) n and kappa = a/b per DEM case (microplast-calibrate; starts 50/100/200 kPa, x <= 4; 95 % intervals)'
set logscale x
set xrange [350:8000]
set grid
set xlabel 'disks'
set key top right
set ylabel 'n of eqs. (7), (10)'
plot 'docs/dem_studies/fits/fits_plot.dat' u ($8==1?$1:1/0):2:3:4 w yerrorbars pt 7 ps 1.3 t 'preparation at 16 deg (presets)',      '' u ($8==0?$1*1.04:1/0):2:9 w labels point pt 6 ps 1.3 offset 2,0 t 'other preparations (label)',      1 dt 3 lc rgb 'black' t 'validation limit n <= 1', 0.6 dt 2 lc rgb 'red' t 'paper 0.6'
set ylabel 'kappa = a/b (total normalisation)'
plot 'docs/dem_studies/fits/fits_plot.dat' u ($8==1?$1:1/0):5:6:7 w yerrorbars pt 7 ps 1.3 t 'preparation at 16 deg (presets)',      '' u ($8==0?$1*1.04:1/0):5:9 w labels point pt 6 ps 1.3 offset 2,0 t 'other preparations (label)',      0.813 dt 2 lc rgb 'red' t 'paper 0.813'
unset multiplot
