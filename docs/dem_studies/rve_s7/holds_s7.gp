set terminal pngcairo size 1400,600 font ',11'
set output 'docs/dem_studies/rve_s7/holds_s7.png.tmp'
set termoption noenhanced
array T[10] = ['isotropic_500_s1 (500)', 'isotropic_500_s2 (500)', 'isotropic_500_s3 (500)', 'isotropic_1500_s1 (1500)', 'isotropic_1500_s2 (1500)', 'isotropic_1500_s3 (1500)', 'isotropic_5651_s1 (5651)', 'isotropic_20000_s1 (20000)', 'isotropic_5651_seed4 (5651)', 'isotropic_5651_seed5 (5651)']
set multiplot layout 1,2 title 'isotropic preset at the fixed servo: loading holds 5 kPa -> 1 MPa, by specimen size and seed'
set logscale x
set xrange [3:2000]
set grid
set key bottom left font ',9'
set xlabel 'p [kPa]'
set ylabel 'e - e(5 kPa)'
plot for [i=0:9] 'docs/dem_studies/rve_s7/holds_s7_plot.dat' index i using 1:2 with linespoints pt 7 ps 0.8 title T[i+1]
set key top left font ',9'
set ylabel 'coordination number Z (all disks)'
plot for [i=0:9] 'docs/dem_studies/rve_s7/holds_s7_plot.dat' index i using 1:3 with linespoints pt 7 ps 0.8 title T[i+1]
unset multiplot
