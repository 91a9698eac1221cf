set terminal pngcairo size 1500,1000 font ',11'
set output '/work/main/docs/dem_studies/prep.png'
set termoption noenhanced
set multiplot layout 2,2 title 'Preparation study (walls, Table 1, working friction 16 deg from the 5 kPa hold on)'
set grid
set key bottom right
set xlabel 'preparation friction angle [deg] (30, 60: walls as frictional as the disks)'
set ylabel 'e0 at p = 5 kPa'
set arrow 1 from graph 0, first 0.2685 to graph 1, first 0.2685 nohead dt 2 lc rgb 'red'
set label 1 'paper e0 = 0.2685' at graph 0.02, first 0.2695 tc rgb 'red'
plot '/work/main/docs/dem_studies/prep_points.dat' u 1:($5==1500?$2:1/0) w p pt 7 ps 1.5 t '1500 disks', '' u 1:($5==500?$2:1/0) w p pt 6 ps 1.2 t '500 disks (seeds)'
unset arrow 1; unset label 1
set xlabel 'e0 at p = 5 kPa'
set ylabel 'peak sigma_1/sigma_3 at p = 50 kPa (walls, 0.5 % window)'
set arrow 2 from graph 0, first 2.2 to graph 1, first 2.2 nohead dt 2 lc rgb 'red'
set arrow 3 from first 0.2685, graph 0 to first 0.2685, graph 1 nohead dt 2 lc rgb 'red'
set yrange [1.5:2.5]
set object 1 rect from graph 0, first 2.05 to graph 1, first 2.35 fc rgb '#ffe0e0' fs solid 0.3 noborder behind
plot '/work/main/docs/dem_studies/prep_points.dat' u 2:($5==1500?$3:1/0):4 w labels point pt 7 offset 1,0.6 t '1500 disks', '' u 2:($5==500?$3:1/0) w p pt 6 ps 1.2 t '500 disks (seeds)'
unset arrow 2; unset arrow 3; unset object 1
set yrange [*:*]
set datafile separator ','
set logscale x
set xlabel 'p [kPa]'
set xrange [3:2000]
set ylabel 'void ratio e (hold ends, 1500 disks)'
set key outside right
plot '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f00_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f00_1500_s1', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f05_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f05_1500_s1', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f10_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f10_1500_s1', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f16_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f16_1500_s1', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f16_1500_s2' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f16_1500_s2', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f16_1500_s3' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f16_1500_s3', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f30w30_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f30w30_1500_s1', '/work/main/docs/dem_studies/prep_elgp.csv' u ((strcol(1) eq 'f60w60_1500_s1' && strcol(4) ne 'prep') ? $2 : 1/0):3 w lp pt 7 ps 0.7 t 'f60w60_1500_s1'
unset logscale x
set xrange [*:*]
set yrange [1.2:2.4]
set xlabel 'eps_1'
set ylabel 'sigma_1/sigma_3 (0.5 % window), 1500 disks, p = 50 kPa'
set key outside right
plot '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f00_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f00_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f05_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f05_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f05sw16_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f05sw16_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f10_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f10_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f16_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f16_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f16sw16_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f16sw16_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f30w30_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f30w30_1500_s1', '/work/main/docs/dem_studies/prep_fig3.csv' u ((strcol(1) eq 'f60w60_1500_s1') ? $2 : 1/0):3 w l lw 2 t 'f60w60_1500_s1', 2.2 dt 2 lc rgb 'red' t 'paper peak'
unset multiplot
