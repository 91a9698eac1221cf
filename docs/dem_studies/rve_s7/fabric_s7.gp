set terminal pngcairo size 1500,500 font ',11'
set output '/work/main/docs/dem_studies/rve_s7/fabric_s7.png'
set multiplot layout 1,3 title 'RVE size at the fixed servo (sessions 7-8), constant p = 50 kPa (500, 1500 disks: seeds 1-3; 5651: the s6 set; 20000: seed 1, session 8)'
set logscale x; set xrange [300:30000]; set grid; set xlabel 'disks'
set ylabel 'void ratio at 5 kPa'; set key top right
plot '/work/main/docs/dem_studies/rve_s7/fabric_s7_plot.dat' index 0 using 1:2 with points pt 7 ps 1.4 title 'whole box', '' index 0 using 1:3 with points pt 5 ps 1.4 title 'interior (3 d from the walls)'
set ylabel 'contact anisotropy a_c'; set key bottom right; set yrange [0.1:0.32]
plot '/work/main/docs/dem_studies/rve_s7/fabric_s7_plot.dat' index 1 using 1:4 with points pt 7 ps 1.4 title 'eps_1 = 2 %', '' index 2 using 1:4 with points pt 5 ps 1.4 title '4 %', '' index 3 using 1:4 with points pt 9 ps 1.4 title '10 %', '' index 3 using 1:5 with points pt 4 ps 1.4 title '10 %, interior'
set ylabel 'interior coordination Z / sliding fraction x 10'; set autoscale y; set key bottom right
plot '/work/main/docs/dem_studies/rve_s7/fabric_s7_plot.dat' index 0 using 1:6 with points pt 7 ps 1.4 title 'Z interior, 5 kPa', '' index 1 using 1:6 with points pt 5 ps 1.4 title 'Z interior, eps_1 = 2 %', '' index 1 using 1:($7*10) with points pt 9 ps 1.4 title 'sliding x 10, 2 %'
unset multiplot
