set terminal pngcairo size 1000,700 font ',12'
set output '/work/main/docs/dem_studies/elgp_5651.png'
set datafile separator ','
set logscale x
set key bottom left
set xlabel 'p [kPa]'
set ylabel 'void ratio e'
set title 'Isotropic compression, 5651 disks: DEM holds vs. a linear elastic specimen (K = 1858 MPa)'
plot '/work/main/docs/dem_studies/elgp_5651.csv' every ::1 using 1:2 with linespoints pt 7 lc rgb '#cc0000' title 'DEM holds (loading, unload-reload)', \
     '' every ::1 using 1:4 with lines lw 2 dt 2 lc rgb '#333333' title 'e0 - (1+e0) (p - p0)/K, constant K'
